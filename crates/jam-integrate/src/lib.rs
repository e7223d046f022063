//! jam-integrate
