//! Stepping the coupled supersystem.
