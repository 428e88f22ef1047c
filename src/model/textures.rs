//! Bark and leaf textures (filled below).
