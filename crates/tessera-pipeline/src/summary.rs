//! The typed summary of a job: what was read, what was cut, what each piece is and where it
//! went, per-colour totals. Serialized as `summary.json` (keys in sorted order, so the file
//! is stable whatever the field order here).

use serde::Serialize;
use tessera_repair::RepairReport;

/// Everything a job produced, as written to `summary.json`.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// The input and what repair did.
    pub input: InputSummary,
    /// The output file and format.
    pub output: OutputSummary,
    /// What the Voronoi hollow-out did (absent: there was none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hollow: Option<tessera_cut::voronoi::hollow::HollowReport>,
    /// The cutting sets in order.
    pub sets: Vec<SetSummary>,
    /// Sum of the pieces' volumes (mm³).
    pub total_volume: f64,
    /// Every piece, in order (numbered from 1).
    pub pieces: Vec<PieceSummary>,
    /// Totals per colour, in filament-slot order.
    pub colors: Vec<ColorSummary>,
    /// Filament density used for the masses (g/cm³).
    pub density_g_cm3: f64,
    /// The layout.
    pub layout: LayoutSummary,
    /// Every cap made.
    pub caps: Vec<CapSummary>,
    /// The connectors (`[[connectors]]`): settings, every connector placed, caps without.
    pub connectors: ConnectorsSummary,
    /// Warnings, one line each.
    pub warnings: Vec<String>,
}

/// The input of a job.
#[derive(Clone, Debug, Serialize)]
pub struct InputSummary {
    /// As the user named it.
    pub file: String,
    /// Format name.
    pub format: String,
    /// Triangles in the file.
    pub triangles: usize,
    /// Volume after repair (mm³).
    pub volume: f64,
    /// What repair did.
    pub repair: RepairReport,
    /// What the self-union did (absent: it did not run; `changed: false`: nothing crossed).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub union: Option<tessera_union::UnionReport>,
}

/// The output of a job.
#[derive(Clone, Debug, Serialize)]
pub struct OutputSummary {
    /// The output file's name (none for a folder of pieces).
    pub file: Option<String>,
    /// Its format (`Folder`, `ThreeMf`, ...).
    pub format: String,
    /// The 3MF flavour.
    pub flavor: String,
    /// Files written besides the pieces (plates).
    pub extra_files: Vec<String>,
    /// Every file this job wrote into the output folder (names): outputs, side files,
    /// previews. A re-run into the same folder removes those it does not write again.
    pub files: Vec<String>,
}

/// One cutting set as given.
#[derive(Clone, Debug, Serialize)]
pub struct SetSummary {
    /// Its kind (`slabs`, `plane`, ...).
    pub kind: String,
    /// Its spelling.
    pub spec: String,
}

/// One piece.
#[derive(Clone, Debug, Serialize)]
pub struct PieceSummary {
    /// Number (1-based).
    pub id: usize,
    /// Its STL file in a folder output (empty otherwise).
    pub file: String,
    /// Its cell index per cutting set.
    pub cell: Vec<u32>,
    /// Triangles as written (f32, slivers collapsed).
    pub triangles: usize,
    /// Cap triangles.
    pub cap_triangles: usize,
    /// Volume of the exact piece (mm³).
    pub volume: f64,
    /// Area of the exact piece (mm²).
    pub area: f64,
    /// Closed: every edge on exactly two faces in opposite directions.
    pub closed: bool,
    /// Bounding box where it was cut.
    pub bbox: BoxSummary,
    /// Bounding box where the layout put it.
    pub placed_bbox: BoxSummary,
    /// Plate number (1-based).
    pub plate: usize,
    /// Pieces it shares a cap with (1-based).
    pub neighbors: Vec<u32>,
    /// Colour name.
    pub color: String,
    /// `#rrggbb`.
    pub color_hex: String,
    /// Group.
    pub group: String,
    /// Filament slot (1-based).
    pub slot: u32,
}

/// An axis-aligned box.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct BoxSummary {
    /// Lowest corner.
    pub min: [f64; 3],
    /// Highest corner.
    pub max: [f64; 3],
}

impl From<tessera_mesh::Aabb> for BoxSummary {
    fn from(b: tessera_mesh::Aabb) -> Self {
        BoxSummary {
            min: b.min,
            max: b.max,
        }
    }
}

/// Totals of one colour.
#[derive(Clone, Debug, Serialize)]
pub struct ColorSummary {
    /// Colour name.
    pub name: String,
    /// `#rrggbb`.
    pub hex: String,
    /// Filament slot (1-based).
    pub slot: u32,
    /// Its pieces (1-based).
    pub pieces: Vec<usize>,
    /// Total volume (mm³).
    pub volume: f64,
    /// Filament mass (g).
    pub mass_g: f64,
}

/// The layout.
#[derive(Clone, Debug, Serialize)]
pub struct LayoutSummary {
    /// `assembled`, `exploded` or `plates`.
    pub mode: String,
    /// The plates.
    pub plates: Vec<tessera_design::layout::Plate>,
}

/// One cap.
#[derive(Clone, Debug, Serialize)]
pub struct CapSummary {
    /// Cutting set index (0-based, as in the cut's data).
    pub set: usize,
    /// Surface index within the set.
    pub plane: u32,
    /// The cell it cut.
    pub cell: Vec<u32>,
    /// Unit normal.
    pub normal: [f64; 3],
    /// Area (mm²).
    pub area: f64,
    /// Triangles (each side).
    pub triangles: usize,
    /// Cross-section loops.
    pub loops: usize,
}

/// The connectors of a job.
#[derive(Clone, Debug, Default, Serialize)]
pub struct ConnectorsSummary {
    /// The settings used, as `KIND:key=value,...` spellings (the clearance chosen included).
    pub specs: Vec<String>,
    /// Every connector placed.
    pub placed: Vec<ConnectorSummary>,
    /// Caps that got none, with the reason (pieces numbered from 1).
    pub skipped: Vec<tessera_connect::Skipped>,
    /// Caps with a single round connector (the pieces can turn; pieces from 1).
    pub can_turn: Vec<tessera_connect::CapRef>,
}

/// One connector.
#[derive(Clone, Debug, Serialize)]
pub struct ConnectorSummary {
    /// Index (0-based).
    pub index: u32,
    /// `dowel`, `plug`, `key` or `magnet`.
    pub kind: tessera_connect::Kind,
    /// `cylinder`, `square`, `hex`, ...
    pub shape: String,
    /// Cutting set (0-based, as in `caps`).
    pub set: usize,
    /// Plane within the set (0-based).
    pub plane: u32,
    /// The two pieces joined (1-based): below the plane, above it.
    pub pieces: [u32; 2],
    /// Centre on the cap (mm, where the piece was cut).
    pub position: [f64; 3],
    /// Axis (the plane's unit normal).
    pub axis: [f64; 3],
    /// Diameter of pin, peg or magnet (mm; across flats for prisms).
    pub size: f64,
    /// Depth per side (mm; magnet height for magnets).
    pub depth: f64,
    /// Clearance per side (mm).
    pub clearance: f64,
    /// Hole depth in each piece (0: a peg).
    pub hole_depth: [f64; 2],
    /// The pin's piece (1-based), for dowels.
    pub pin: Option<u32>,
}

impl ConnectorsSummary {
    /// The summary of a connector report (piece numbers turned 1-based).
    pub fn of(
        specs: &[tessera_connect::ConnectorSpec],
        r: &tessera_connect::ConnectReport,
    ) -> Self {
        let one = |p: [u32; 2]| [p[0] + 1, p[1] + 1];
        ConnectorsSummary {
            specs: specs.iter().map(|s| s.spelling()).collect(),
            placed: r
                .connectors
                .iter()
                .map(|c| ConnectorSummary {
                    index: c.index,
                    kind: c.kind,
                    shape: c.shape.clone(),
                    set: c.set,
                    plane: c.plane,
                    pieces: one(c.pieces),
                    position: c.position,
                    axis: c.axis,
                    size: c.size,
                    depth: c.depth,
                    clearance: c.clearance,
                    hole_depth: c.hole_depth,
                    pin: c.pin.map(|p| p.0 + 1),
                })
                .collect(),
            skipped: r
                .skipped
                .iter()
                .map(|s| tessera_connect::Skipped {
                    pieces: one(s.pieces),
                    ..s.clone()
                })
                .collect(),
            can_turn: r
                .can_turn
                .iter()
                .map(|c| tessera_connect::CapRef {
                    pieces: one(c.pieces),
                    ..c.clone()
                })
                .collect(),
        }
    }
}

impl Summary {
    /// The summary as `summary.json` holds it (pretty, keys sorted).
    pub fn to_json_string(&self) -> Result<String, serde_json::Error> {
        // Through a Value: its maps are sorted, so the file doesn't depend on field order.
        serde_json::to_string_pretty(&serde_json::to_value(self)?)
    }
    /// The summary as a JSON value (keys sorted).
    pub fn to_json_value(&self) -> Result<serde_json::Value, serde_json::Error> {
        serde_json::to_value(self)
    }
}
