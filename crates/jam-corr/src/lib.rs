//! jam-corr (under construction)
