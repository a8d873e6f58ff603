//! What a surface hands the palette: which part of a wall, which kind of ground, a sample of
//! the smoke. Its own file so the surfaces and the palette both read it and neither reads the
//! other's insides.

/// A part of a wall.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Part {
    Wall,
    /// A floor line between storeys.
    Band,
    Frame,
    /// A closed window; `tint` in 0..1 picks how much light is behind it.
    Glass {
        tint: f32,
    },
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum GroundKind {
    Grass,
    Pavement,
    Road,
}

/// A sample of the smoke plume in front of a pixel: how opaque, and how high in the plume
/// (0 at the window, 1 at its top) it is on the whole.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Smoke {
    pub alpha: f32,
    pub rise: f32,
    /// The nearer sheet's ray parameter (its depth, for the haze).
    pub t: f32,
}
