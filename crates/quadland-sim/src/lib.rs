//! quadland-sim (being written)
