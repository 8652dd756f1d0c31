//! quadland-py (being written)
