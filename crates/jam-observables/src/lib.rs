//! jam-observables (under construction)
