//! jam-fit (under construction)
