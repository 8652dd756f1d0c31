//! The 3-D scene of a protobuf log, in Foxglove's own schemas: `/scene`
//! (`foxglove.SceneUpdate`, written once at t = 0) places three entities, each locked to
//! its frame, and `/tf` (`foxglove.FrameTransforms`) moves the frames:
//!
//! | frame       | moves with            | entity |
//! |-------------|-----------------------|--------|
//! | `world`     | (fixed; z up, m)      | — |
//! | `deck`      | z_d, the platform     | a 2 × 2 m grey slab, its top at z_d |
//! | `vehicle`   | z, the vehicle        | a 0.5 × 0.5 m body and four rotors, its feet at z |
//! | `reference` | z_r, the reference    | a green ring at z_r |
//!
//! Heights only (the model is vertical); x and y are 0. The transforms are written when a
//! `/truth` or `/reference` message moves a frame, at most every [`TF_PERIOD_NS`].

use foxglove::Encode;
use foxglove::messages::{
    Color, CubePrimitive, CylinderPrimitive, FrameTransform, FrameTransforms, Pose, Quaternion,
    SceneEntity, SceneUpdate, Timestamp, Vector3,
};
use prost::Message as _;

/// Topic of the scene entities.
pub const SCENE_TOPIC: &str = "/scene";
/// Topic of the frame transforms.
pub const TF_TOPIC: &str = "/tf";
/// The fixed frame.
pub const WORLD_FRAME: &str = "world";

/// A schema as the log registers it.
#[derive(Debug, Clone)]
pub struct SchemaData {
    /// Schema name (`foxglove.SceneUpdate`, …).
    pub name: String,
    /// Schema encoding (`protobuf`).
    pub encoding: String,
    /// The `FileDescriptorSet`.
    pub data: Vec<u8>,
}

fn schema_of<T: Encode>() -> Option<SchemaData> {
    T::get_schema().map(|s| SchemaData {
        name: s.name.clone(),
        encoding: s.encoding.clone(),
        data: s.data.to_vec(),
    })
}

/// The scene topics and Foxglove's schemas for them.
pub fn schemas() -> Vec<(&'static str, SchemaData)> {
    [
        (SCENE_TOPIC, schema_of::<SceneUpdate>()),
        (TF_TOPIC, schema_of::<FrameTransforms>()),
    ]
    .into_iter()
    .filter_map(|(t, s)| s.map(|s| (t, s)))
    .collect()
}

/// The heights a message gives the scene's frames, m (`None`: not this one).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Moves {
    /// z_d.
    pub deck: Option<f64>,
    /// z.
    pub vehicle: Option<f64>,
    /// z_r.
    pub reference: Option<f64>,
}

/// The transforms are written at most this often, ns of log time (50 Hz: a 3-D view needs
/// no more; the plots read the full-rate topics).
pub const TF_PERIOD_NS: u64 = 20_000_000;

/// The frames' newest heights, and when their transforms were last written.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Frames {
    deck: Option<f64>,
    vehicle: Option<f64>,
    reference: Option<f64>,
    last_ns: Option<u64>,
    /// The message, kept so that its strings are built once.
    msg: FrameTransforms,
    /// The encoding buffer.
    buf: Vec<u8>,
}

fn timestamp(nanos: u64) -> Timestamp {
    Timestamp::new(
        u32::try_from(nanos / 1_000_000_000).unwrap_or(u32::MAX),
        (nanos % 1_000_000_000) as u32,
    )
}

fn up(z: f64) -> Option<Vector3> {
    Some(Vector3 {
        x: 0.0,
        y: 0.0,
        z: if z.is_finite() { z } else { 0.0 },
    })
}

fn identity() -> Option<Quaternion> {
    Some(Quaternion {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 1.0,
    })
}

impl Frames {
    /// Applies `moves`; the encoded `FrameTransforms` of every frame known so far when one
    /// moved and [`TF_PERIOD_NS`] has passed since the last (the first always).
    pub fn update(&mut self, moves: Moves, nanos: u64) -> Option<&[u8]> {
        let mut moved = false;
        for (slot, new) in [
            (&mut self.deck, moves.deck),
            (&mut self.vehicle, moves.vehicle),
            (&mut self.reference, moves.reference),
        ] {
            if let Some(z) = new {
                *slot = Some(z);
                moved = true;
            }
        }
        let due = self
            .last_ns
            .is_none_or(|last| nanos >= last.saturating_add(TF_PERIOD_NS));
        if !(moved && due) {
            return None;
        }
        self.last_ns = Some(nanos);
        self.msg.transforms.clear();
        for (frame, z) in [
            ("deck", self.deck),
            ("vehicle", self.vehicle),
            ("reference", self.reference),
        ] {
            if let Some(z) = z {
                self.msg.transforms.push(FrameTransform {
                    timestamp: Some(timestamp(nanos)),
                    parent_frame_id: WORLD_FRAME.to_string(),
                    child_frame_id: frame.to_string(),
                    translation: up(z),
                    rotation: identity(),
                });
            }
        }
        self.buf.clear();
        prost::Message::encode(&self.msg, &mut self.buf).ok()?;
        Some(&self.buf)
    }
}

fn pose(x: f64, y: f64, z: f64) -> Option<Pose> {
    Some(Pose {
        position: Some(Vector3 { x, y, z }),
        orientation: identity(),
    })
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Option<Color> {
    Some(Color { r, g, b, a })
}

/// A flat cylinder of `diameter` and `height`, m.
fn disc(pose: Option<Pose>, diameter: f64, height: f64, color: Option<Color>) -> CylinderPrimitive {
    CylinderPrimitive {
        pose,
        size: Some(Vector3 {
            x: diameter,
            y: diameter,
            z: height,
        }),
        bottom_scale: 1.0,
        top_scale: 1.0,
        color,
    }
}

fn entity(frame: &str, id: &str) -> SceneEntity {
    SceneEntity {
        timestamp: Some(timestamp(0)),
        frame_id: frame.to_string(),
        id: id.to_string(),
        // No lifetime: the entity stays until deleted.
        lifetime: None,
        frame_locked: true,
        ..SceneEntity::default()
    }
}

/// The encoded `SceneUpdate` that places the deck, the vehicle and the reference marker.
pub fn scene_update() -> Vec<u8> {
    let mut deck = entity("deck", "deck");
    deck.cubes.push(CubePrimitive {
        // Its top face at the frame's origin (z_d).
        pose: pose(0.0, 0.0, -0.025),
        size: Some(Vector3 {
            x: 2.0,
            y: 2.0,
            z: 0.05,
        }),
        color: color(0.55, 0.57, 0.6, 1.0),
    });
    let mut vehicle = entity("vehicle", "vehicle");
    vehicle.cubes.push(CubePrimitive {
        // The body above the frame's origin (its feet at z).
        pose: pose(0.0, 0.0, 0.06),
        size: Some(Vector3 {
            x: 0.25,
            y: 0.25,
            z: 0.08,
        }),
        color: color(0.1, 0.35, 0.85, 1.0),
    });
    for (x, y) in [(0.2, 0.2), (-0.2, 0.2), (0.2, -0.2), (-0.2, -0.2)] {
        let rotor = disc(pose(x, y, 0.1), 0.2, 0.01, color(0.2, 0.2, 0.2, 0.8));
        vehicle.cylinders.push(rotor);
    }
    let mut reference = entity("reference", "reference");
    let ring = disc(pose(0.0, 0.0, 0.0), 0.7, 0.005, color(0.1, 0.8, 0.3, 0.5));
    reference.cylinders.push(ring);
    SceneUpdate {
        deletions: Vec::new(),
        entities: vec![deck, vehicle, reference],
    }
    .encode_to_vec()
}
