//! The site as a scene: the building through the target, its neighbours and the ground as
//! boxes and a plane in the facade's own frame, and the one ray caster that finds what a ray
//! meets first (for the picture, the rangefinder and the sprites' occlusion).

use nalgebra::Vector3;

use super::snapshot::Site;
use super::vec3::V3;
use crate::dynamics::GROUND_DOWN_M;

/// The facade's frame: x along the wall (to the right seen from in front of it), y out of the
/// wall (towards the launch point), z up; origin on the ground below the target window's centre.
/// Every box of the scene is axis-aligned in it, so a ray meets one with a slab test.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct LocalFrame {
    origin: Vector3<f64>,
    along: Vector3<f64>,
    out: Vector3<f64>,
}

const UP_NED: Vector3<f64> = Vector3::new(0.0, 0.0, -1.0);

impl LocalFrame {
    pub fn point(&self, p: &Vector3<f64>) -> V3 {
        self.direction(&(p - self.origin))
    }

    pub fn direction(&self, d: &Vector3<f64>) -> V3 {
        V3::new(
            d.dot(&self.along) as f32,
            d.dot(&self.out) as f32,
            d.dot(&UP_NED) as f32,
        )
    }

    pub fn ned_of(&self, p: V3) -> Vector3<f64> {
        self.origin
            + self.along * f64::from(p.x)
            + self.out * f64::from(p.y)
            + UP_NED * f64::from(p.z)
    }
}

/// How a block's walls are dressed: a regular grid of windows between floor lines.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Skin {
    /// Index into the palette's building colours.
    pub kind: usize,
    /// Half a window's width and height, m.
    pub half_window: (f32, f32),
    /// Window columns' spacing along a wall, and the storey height, m, and their inverses.
    pub column: f32,
    pub storey: f32,
    pub per_column: f32,
    pub per_storey: f32,
    /// Height of a row of windows' centres, m (other rows are whole storeys from it).
    pub row_centre: f32,
}

/// The columns of windows on one wall: centred on `centre` (along the wall), `columns` each
/// side of the middle one.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Grid {
    pub centre: f32,
    pub columns: f32,
}

/// A building: a box `lo`..`hi` in the local frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Block {
    pub lo: V3,
    pub hi: V3,
    pub skin: Skin,
    /// The window grid of each wall, by face (0 −x, 1 +x, 2 −y, 3 +y).
    pub grids: [Grid; 4],
    /// Sunlight on each face (0 −x, 1 +x, 2 −y, 3 +y, 4 −z, 5 +z), 0..1.
    pub light: [f32; 6],
}

/// The main building (block 0) has the target window on this face (+y, facing the launch point).
pub(crate) const TARGET_FACE: u8 = 3;
/// The roof of any block.
pub(crate) const ROOF_FACE: u8 = 5;

/// The target window, open, in the local frame: centred on x = 0, in the wall y = 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Opening {
    pub centre_z: f32,
    pub half_width: f32,
    pub half_height: f32,
}

/// What a ray met first.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Surface {
    Sky,
    Ground,
    Face { block: u8, face: u8 },
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Hit {
    /// Ray parameter at the hit (the distance if the direction is a unit vector).
    pub t: f32,
    pub surface: Surface,
}

/// The scene of a site.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    pub(crate) site: Site,
    pub(crate) frame: LocalFrame,
    pub(crate) blocks: Vec<Block>,
    pub(crate) opening: Opening,
    /// Towards the sun, local frame, unit.
    pub(crate) sun: V3,
    /// The street in front of the building: from `street.0` to `street.1` m out from the wall,
    /// with a pavement either side.
    pub(crate) street: (f32, f32),
    /// Sunlight on the ground, 0..1.
    pub(crate) ground_light: f32,
}

/// The ambient share of the light on a face turned away from the sun.
const AMBIENT: f32 = 0.58;
/// Storeys of the main building above the target's.
const STOREYS_ABOVE: f32 = 3.0;
/// Window columns of the main building each side of the target's.
const COLUMNS_EACH_SIDE: f32 = 5.0;
/// The main building's depth behind the facade, m.
const MAIN_DEPTH_M: f32 = 18.0;
/// No window starts lower than this or ends nearer the roof than `ROOF_MARGIN_M`, m.
pub(crate) const SILL_MIN_M: f32 = 0.9;
pub(crate) const ROOF_MARGIN_M: f32 = 0.5;
/// The pavement's width in front of each side of the street, m.
const PAVEMENT_M: f32 = 4.0;

impl Scene {
    /// The building through the site's target, its neighbours and the ground. Refuses a site
    /// that cannot make one (a wall that is not vertical, a window below the ground …).
    pub fn new(site: &Site) -> Result<Self, String> {
        let f = &site.facade;
        let finite = |v: &Vector3<f64>| v.iter().all(|c| c.is_finite());
        if !(finite(&f.point) && finite(&f.window_centre) && finite(&site.launch_point)) {
            return Err("the facade and launch point must be finite".into());
        }
        let (ww, wh) = (f.window_width, f.window_height);
        if !(ww > 0.0 && ww <= 50.0 && wh > 0.0 && wh <= 50.0) {
            return Err(format!(
                "window {ww} m × {wh} m: each side must be above 0 and at most 50 m"
            ));
        }
        let out = Vector3::new(f.normal.x, f.normal.y, 0.0);
        let out = out
            .try_normalize(1e-6)
            .filter(|_| f.normal.norm() > 0.0 && out.norm() / f.normal.norm() > 0.99)
            .ok_or_else(|| format!("the facade's normal {} is not horizontal", f.normal))?;
        // The window's centre on the wall's plane, and the ground below it.
        let centre = f.window_centre - out * (f.window_centre - f.point).dot(&out);
        let centre_height = GROUND_DOWN_M - centre.z;
        if centre_height - wh / 2.0 < 0.0 || centre_height > 1000.0 {
            return Err(format!(
                "the window's centre {centre_height} m above the ground: it must lie between \
                 the ground and 1000 m"
            ));
        }
        let frame = LocalFrame {
            origin: Vector3::new(centre.x, centre.y, GROUND_DOWN_M),
            along: (-out).cross(&UP_NED),
            out,
        };
        let sun = V3::new(0.5, 0.55, 0.67).normalized();
        let opening = Opening {
            centre_z: centre_height as f32,
            half_width: ww as f32 / 2.0,
            half_height: wh as f32 / 2.0,
        };
        // The building across the street stands well behind the launch point.
        let across = (frame.point(&site.launch_point).y.max(0.0) + 22.0).max(26.0);
        Ok(Self {
            site: *site,
            frame,
            blocks: layout(&opening, across, sun),
            opening,
            sun,
            street: (PAVEMENT_M, across - PAVEMENT_M),
            ground_light: AMBIENT + (1.0 - AMBIENT) * sun.z.max(0.0),
        })
    }

    /// What a laser along `direction` from `origin` (NED) meets first, m; None if it meets only
    /// sky. The open target window returns it: the fire and smoke filling it do.
    pub fn range(&self, origin: &Vector3<f64>, direction: &Vector3<f64>) -> Option<f64> {
        let d = self.frame.direction(&direction.try_normalize(1e-12)?);
        let hit = Rays::new(self, self.frame.point(origin)).trace(d);
        (hit.surface != Surface::Sky).then_some(f64::from(hit.t))
    }
}

/// The blocks: the main building through the target (block 0) and three neighbours, the
/// opposite one across the street, `across` m from the wall.
fn layout(opening: &Opening, across: f32, sun: V3) -> Vec<Block> {
    let (hw, hh) = (opening.half_width, opening.half_height);
    let storey = (2.0 * hh + 1.4).max(3.2);
    let column = (2.0 * hw + 1.6).max(2.8);
    let main_half = (COLUMNS_EACH_SIDE + 0.5) * column;
    let roof = opening.centre_z + storey * (STOREYS_ABOVE + 0.5);
    let skin = |kind, half_window, column: f32, storey: f32, row_centre| Skin {
        kind,
        half_window,
        column,
        storey,
        per_column: 1.0 / column,
        per_storey: 1.0 / storey,
        row_centre,
    };
    let main = skin(0, (hw, hh), column, storey, opening.centre_z);
    [
        (
            V3::new(-main_half, -MAIN_DEPTH_M, 0.0),
            V3::new(main_half, 0.0, roof),
            main,
        ),
        (
            V3::new(main_half + 8.0, -22.0, 0.0),
            V3::new(main_half + 30.0, -4.0, 21.0),
            skin(1, (0.7, 0.75), 3.0, 3.0, 2.0),
        ),
        (
            V3::new(-main_half - 24.0, -16.0, 0.0),
            V3::new(-main_half - 7.0, 1.0, (roof + 12.0).max(48.0)),
            skin(2, (0.75, 1.2), 1.8, 3.6, 2.2),
        ),
        (
            V3::new(-22.0, across, 0.0),
            V3::new(22.0, across + 14.0, 15.0),
            skin(3, (0.6, 0.7), 3.2, 3.0, 1.9),
        ),
    ]
    .into_iter()
    .map(|(lo, hi, skin)| block(lo, hi, skin, sun))
    .collect()
}

fn block(lo: V3, hi: V3, skin: Skin, sun: V3) -> Block {
    // Columns that fit each wall with a margin at its corners, centred on it.
    let grid = |from: f32, to: f32| Grid {
        centre: (from + to) / 2.0,
        columns: (((to - from) / 2.0 - skin.half_window.0 - 0.6) / skin.column)
            .floor()
            .max(0.0),
    };
    let normals = [
        V3::new(-1.0, 0.0, 0.0),
        V3::new(1.0, 0.0, 0.0),
        V3::new(0.0, -1.0, 0.0),
        V3::new(0.0, 1.0, 0.0),
        V3::new(0.0, 0.0, -1.0),
        V3::new(0.0, 0.0, 1.0),
    ];
    Block {
        lo,
        hi,
        skin,
        grids: [
            grid(lo.y, hi.y),
            grid(lo.y, hi.y),
            grid(lo.x, hi.x),
            grid(lo.x, hi.x),
        ],
        light: normals.map(|n| AMBIENT + (1.0 - AMBIENT) * n.dot(sun).max(0.0)),
    }
}

/// Rays from one origin: each box's corners relative to it, computed once per frame.
pub(crate) struct Rays<'a> {
    pub scene: &'a Scene,
    pub origin: V3,
    relative: Vec<(V3, V3)>,
}

/// The lowest a ray starts, m: a camera on the ground still sees the ground ahead of it.
const MIN_HEIGHT_M: f32 = 0.02;

/// Where the rays of a lens at `lens` (local frame) start: at the lens, or `MIN_HEIGHT_M` up.
pub(crate) fn ray_origin(lens: V3) -> V3 {
    V3::new(lens.x, lens.y, lens.z.max(MIN_HEIGHT_M))
}

impl<'a> Rays<'a> {
    pub fn new(scene: &'a Scene, origin: V3) -> Self {
        let origin = ray_origin(origin);
        let relative = scene
            .blocks
            .iter()
            .map(|b| (b.lo - origin, b.hi - origin))
            .collect();
        Self {
            scene,
            origin,
            relative,
        }
    }

    /// The first surface along `d` (local frame, any length). A box the origin is inside is
    /// not seen (a camera that flew into a wall sees through it).
    pub fn trace(&self, d: V3) -> Hit {
        self.trace_among(d, |_| true)
    }

    /// The hit of `d` on `surface`, known to be the first it meets: the very `t` `trace`
    /// would find, for a division instead of a search.
    #[inline]
    pub fn hit_on(&self, surface: Surface, d: V3) -> Hit {
        let t = match surface {
            Surface::Sky => f32::INFINITY,
            Surface::Ground => -self.origin.z * (1.0 / d.z),
            Surface::Face { block, face } => {
                let axis = usize::from(face / 2);
                let (lo, hi) = self.relative[usize::from(block)];
                let plane = if face % 2 == 0 { lo } else { hi };
                plane.axis(axis) * (1.0 / d.axis(axis))
            }
        };
        Hit { t, surface }
    }

    /// `trace` among the blocks `candidate` admits (the renderer culls those a pixel cannot
    /// see).
    #[inline]
    pub fn trace_among(&self, d: V3, candidate: impl Fn(usize) -> bool) -> Hit {
        let inv = V3::new(1.0 / d.x, 1.0 / d.y, 1.0 / d.z);
        let mut best = Hit {
            t: f32::INFINITY,
            surface: Surface::Sky,
        };
        if d.z < 0.0 {
            best = Hit {
                t: -self.origin.z * inv.z,
                surface: Surface::Ground,
            };
        }
        for (k, (lo, hi)) in self.relative.iter().enumerate() {
            if !candidate(k) {
                continue;
            }
            let (ax, bx) = (lo.x * inv.x, hi.x * inv.x);
            let (ay, by) = (lo.y * inv.y, hi.y * inv.y);
            let (az, bz) = (lo.z * inv.z, hi.z * inv.z);
            let (nx, ny, nz) = (min(ax, bx), min(ay, by), min(az, bz));
            let near = max(max(nx, ny), nz);
            let far = min(min(max(ax, bx), max(ay, by)), max(az, bz));
            if near <= far && near > 0.0 && near < best.t {
                let axis = if near == nx {
                    0
                } else if near == ny {
                    1
                } else {
                    2
                };
                // Entering through the low side when travelling up the axis.
                let face = 2 * axis + u8::from(d.axis(axis as usize) < 0.0);
                best = Hit {
                    t: near,
                    surface: Surface::Face {
                        block: k as u8,
                        face,
                    },
                };
            }
        }
        best
    }
}

/// The smaller of two numbers, as one instruction: a NaN (a ray parallel to a slab, 0 × ∞)
/// gives `b`, which the slab test then rejects or ignores.
#[inline]
fn min(a: f32, b: f32) -> f32 {
    if a < b { a } else { b }
}

#[inline]
fn max(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::dynamics::Facade;

    /// A wall 3 m north of the origin facing south, a 1.2 m × 1.0 m window 20 m up; the launch
    /// point in front of it.
    pub(crate) fn north_wall() -> Site {
        Site {
            facade: Facade {
                point: Vector3::new(3.0, 0.0, 0.0),
                normal: Vector3::new(-1.0, 0.0, 0.0),
                window_centre: Vector3::new(3.0, 0.0, -20.0),
                window_width: 1.2,
                window_height: 1.0,
            },
            launch_point: Vector3::new(0.0, 0.0, -20.0),
        }
    }

    #[test]
    fn the_frame_puts_the_window_at_its_origin_and_the_launch_point_in_front() {
        let scene = Scene::new(&north_wall()).unwrap();
        let w = scene.frame.point(&Vector3::new(3.0, 0.0, -20.0));
        assert!(w.x.abs() < 1e-6 && w.y.abs() < 1e-6 && (w.z - 20.0).abs() < 1e-6);
        let l = scene.frame.point(&Vector3::new(0.0, 0.0, -20.0));
        assert!((l.y - 3.0).abs() < 1e-6, "{l:?}");
        // Facing the wall (north), east is to the right: +x.
        let east = scene.frame.direction(&Vector3::new(0.0, 1.0, 0.0));
        assert!((east.x - 1.0).abs() < 1e-6, "{east:?}");
        let back = scene.frame.ned_of(l);
        assert!((back - Vector3::new(0.0, 0.0, -20.0)).norm() < 1e-5);
    }

    #[test]
    fn a_laser_measures_the_wall_the_ground_and_the_sky() {
        let scene = Scene::new(&north_wall()).unwrap();
        let at = Vector3::new(0.0, 0.0, -20.0);
        let wall = scene.range(&at, &Vector3::new(1.0, 0.0, 0.0)).unwrap();
        assert!((wall - 3.0).abs() < 1e-4, "{wall}");
        // 45° to the east of the wall's normal: still the wall, √2 × 3 m.
        let slant = scene.range(&at, &Vector3::new(1.0, 1.0, 0.0)).unwrap();
        assert!((slant - 3.0 * 2f64.sqrt()).abs() < 1e-4, "{slant}");
        let down = scene.range(&at, &Vector3::new(0.0, 0.0, 1.0)).unwrap();
        assert!((down - 20.0).abs() < 1e-4, "{down}");
        // Straight up from in front of the building: nothing.
        assert_eq!(scene.range(&at, &Vector3::new(0.0, 0.0, -1.0)), None);
        // Away from the wall, level, 10 m up: the 15 m building across the street.
        let low = Vector3::new(0.0, 0.0, -10.0);
        let across = scene.range(&low, &Vector3::new(-1.0, 0.0, 0.0)).unwrap();
        assert!((across - 23.0).abs() < 1e-3, "{across}");
    }

    #[test]
    fn faces_are_named_by_the_side_the_ray_enters() {
        let scene = Scene::new(&north_wall()).unwrap();
        let rays = Rays::new(&scene, V3::new(0.0, 3.0, 20.0));
        let front = rays.trace(V3::new(0.0, -1.0, 0.0));
        assert_eq!(
            front.surface,
            Surface::Face {
                block: 0,
                face: TARGET_FACE
            }
        );
        // From above the roof, looking down.
        let above = Rays::new(&scene, V3::new(0.0, -5.0, 60.0));
        assert_eq!(
            above.trace(V3::new(0.0, 0.0, -1.0)).surface,
            Surface::Face {
                block: 0,
                face: ROOF_FACE
            }
        );
    }

    #[test]
    fn sites_that_make_no_building_are_refused() {
        let mut site = north_wall();
        site.facade.normal = Vector3::new(0.0, 0.0, 1.0);
        assert!(Scene::new(&site).unwrap_err().contains("not horizontal"));
        let mut site = north_wall();
        site.facade.window_width = 0.0;
        assert!(Scene::new(&site).unwrap_err().contains("window 0 m"));
        let mut site = north_wall();
        site.facade.window_centre.z = 0.2;
        assert!(Scene::new(&site).unwrap_err().contains("above the ground"));
        let mut site = north_wall();
        site.launch_point.x = f64::NAN;
        assert!(Scene::new(&site).is_err());
    }
}
