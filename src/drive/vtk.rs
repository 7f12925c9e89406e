//! VTK output for ParaView, as YADE's `VTKRecorder` writes it (its `spheres`, `intr` and
//! `pericell` recorders): every `[run] vtk_every` steps, in `OUT/vtk/`,
//!
//! * `spheres_<step>.vtu`: one vertex per sphere at its position wrapped into the periodic
//!   cell, with `radius`, `velocity`, `angular_velocity` and `id`;
//! * `interactions_<step>.vtu`: one line per live interaction, from the first sphere's wrapped
//!   position to the periodic image of the second it interacts with (so that a pair across the
//!   cell's faces is drawn short, not across the cell), with the forces on the first sphere
//!   (`normal_force` and its `normal_contact_force` and `normal_lubrication_force` parts,
//!   `shear_force` and its two parts), the lubricated gap `u`, `contact` (0/1) and the `ids`;
//! * `cell_<step>.vtu`: the periodic cell as one hexahedron;
//! * `spheres.pvd`, `interactions.pvd`, `cell.pvd`: the time series ParaView opens, rewritten
//!   at every frame from `frames.csv` (`step,time`).
//!
//! An aperiodic scene (`[cell] periodic = false`) has no cell: its spheres are written where
//! they are (never wrapped), its interactions from sphere to sphere, and there is no `cell_*`
//! file nor `cell.pvd` (YADE's `pericell` recorder writes nothing there either).
//!
//! The files are VTK's XML formats in ASCII, written here: a few lines of XML, where the Rust
//! VTK crate `vtkio` has had no stable release since 0.6.3 in 2021 (a 0.7 release candidate
//! since 2024) and would bring nom, quick-xml and serde models for what is a fixed layout.
//! Each file carries its time as the field
//! `TIME`. A resumed run rewrites the frames after its checkpoint with the same numbers (a
//! resume is bit for bit) and keeps the earlier ones.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::drive::checkpoint::io_err;
use crate::drive::protocol::Next;
use crate::drive::stepping::{Observer, StepInfo, Updaters};
use crate::engine::simulation::Simulation;
use crate::error::Error;
use crate::vec3::Vec3;

/// VTK cell type of a vertex.
const VTK_VERTEX: u8 = 1;
/// VTK cell type of a line.
const VTK_LINE: u8 = 3;
/// VTK cell type of a hexahedron.
const VTK_HEXAHEDRON: u8 = 12;

/// The VTK observer: a frame every `every` steps into `dir`.
pub struct VtkLog {
    dir: PathBuf,
    every: u64,
    /// (step, time) of the frames written.
    frames: Vec<(u64, f64)>,
}

impl VtkLog {
    /// A log into `dir` (created), continuing the frames of `frames.csv` up to `from_step`
    /// (those after it are dropped: a resumed run writes them again).
    pub fn new(dir: &Path, every: u64, from_step: u64) -> Result<Self, Error> {
        std::fs::create_dir_all(dir).map_err(io_err(dir))?;
        let frames = std::fs::read_to_string(dir.join("frames.csv"))
            .map(|text| {
                text.lines()
                    .skip(1)
                    .filter_map(|l| {
                        let (s, t) = l.split_once(',')?;
                        Some((s.parse().ok()?, t.parse().ok()?))
                    })
                    .filter(|&(s, _)| s < from_step)
                    .collect()
            })
            .unwrap_or_default();
        Ok(Self {
            dir: dir.to_path_buf(),
            every,
            frames,
        })
    }

    fn frame(&mut self, sim: &Simulation, step: u64, time: f64) -> Result<(), Error> {
        let name = |what: &str| self.dir.join(format!("{what}_{step:09}.vtu"));
        write_atomic(&name("spheres"), &spheres_vtu(sim, time))?;
        write_atomic(&name("interactions"), &interactions_vtu(sim, time))?;
        if sim.periodic() {
            write_atomic(&name("cell"), &cell_vtu(sim, time))?;
        }
        self.frames.push((step, time));
        let mut csv = String::from("step,time\n");
        for (s, t) in &self.frames {
            writeln!(csv, "{s},{}", crate::drive::pair::fmt_f64(*t)).expect("string");
        }
        write_atomic(&self.dir.join("frames.csv"), &csv)?;
        let series: &[&str] = if sim.periodic() {
            &["spheres", "interactions", "cell"]
        } else {
            &["spheres", "interactions"]
        };
        for what in series {
            write_atomic(
                &self.dir.join(format!("{what}.pvd")),
                &pvd(what, &self.frames),
            )?;
        }
        Ok(())
    }
}

impl Observer for VtkLog {
    fn needs_parts(&self, step: u64) -> bool {
        step.is_multiple_of(self.every)
    }
    fn observe(
        &mut self,
        sim: &mut Simulation,
        at: &StepInfo,
        _: &Updaters,
    ) -> Result<Next, Error> {
        if at.step.is_multiple_of(self.every) {
            self.frame(sim, at.step, at.time)?;
        }
        Ok(Next::Continue)
    }
}

fn write_atomic(path: &Path, text: &str) -> Result<(), Error> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text).map_err(io_err(&tmp))?;
    std::fs::rename(&tmp, path).map_err(io_err(path))
}

/// `x` wrapped into the cell: its cell coordinates h⁻¹x taken modulo 1.
fn wrapped(h: &crate::vec3::Mat3, h_inv: &crate::vec3::Mat3, x: &Vec3) -> Vec3 {
    let s = h_inv * x;
    h * s.map(|c| c - c.floor())
}

/// Where `sim` draws each position: wrapped into the periodic cell, or as it is without one.
fn drawn_at(sim: &Simulation) -> impl Fn(&Vec3) -> Vec3 {
    let frame = sim.cell_h().map(|h| {
        let h_inv = h
            .try_inverse()
            .expect("a periodic cell has a non-singular h");
        (*h, h_inv)
    });
    move |x| match &frame {
        Some((h, h_inv)) => wrapped(h, h_inv, x),
        None => *x,
    }
}

/// A `<DataArray>` of `n`-component rows.
fn data_array(
    out: &mut String,
    ty: &str,
    name: &str,
    n: usize,
    values: impl Iterator<Item = String>,
) {
    let comps = if n > 1 {
        format!(" NumberOfComponents=\"{n}\"")
    } else {
        String::new()
    };
    writeln!(
        out,
        "<DataArray type=\"{ty}\" Name=\"{name}\"{comps} format=\"ascii\">"
    )
    .expect("string");
    for v in values {
        out.push_str(&v);
        out.push('\n');
    }
    out.push_str("</DataArray>\n");
}

fn vec3(v: &Vec3) -> String {
    format!("{:e} {:e} {:e}", v.x, v.y, v.z)
}

/// An unstructured grid of `points`, cells of one `cell_type` with `per_cell` points each (in
/// order), and the point or cell data `data` writes.
fn unstructured_grid(
    time: f64,
    points: &[Vec3],
    cell_type: u8,
    per_cell: usize,
    data: &dyn Fn(&mut String),
) -> String {
    let cells = points.len() / per_cell.max(1);
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" \
         byte_order=\"LittleEndian\" header_type=\"UInt64\">\n<UnstructuredGrid>\n",
    );
    s.push_str("<FieldData>\n");
    data_array(
        &mut s,
        "Float64",
        "TIME",
        1,
        std::iter::once(format!("{time:e}")),
    );
    s.push_str("</FieldData>\n");
    writeln!(
        s,
        "<Piece NumberOfPoints=\"{}\" NumberOfCells=\"{cells}\">",
        points.len()
    )
    .expect("string");
    s.push_str("<Points>\n");
    data_array(&mut s, "Float64", "Points", 3, points.iter().map(vec3));
    s.push_str("</Points>\n<Cells>\n");
    data_array(
        &mut s,
        "Int64",
        "connectivity",
        1,
        (0..cells).map(|c| {
            (0..per_cell)
                .map(|k| (c * per_cell + k).to_string())
                .collect::<Vec<_>>()
                .join(" ")
        }),
    );
    data_array(
        &mut s,
        "Int64",
        "offsets",
        1,
        (1..=cells).map(|c| (c * per_cell).to_string()),
    );
    data_array(
        &mut s,
        "UInt8",
        "types",
        1,
        (0..cells).map(|_| cell_type.to_string()),
    );
    s.push_str("</Cells>\n");
    data(&mut s);
    s.push_str("</Piece>\n</UnstructuredGrid>\n</VTKFile>\n");
    s
}

/// The spheres: wrapped positions, radius, velocity, spin, id.
pub fn spheres_vtu(sim: &Simulation, time: f64) -> String {
    let p = &sim.particles;
    let at = drawn_at(sim);
    let points: Vec<Vec3> = p.pos.iter().map(&at).collect();
    unstructured_grid(time, &points, VTK_VERTEX, 1, &|s| {
        s.push_str("<PointData Scalars=\"radius\" Vectors=\"velocity\">\n");
        data_array(
            s,
            "Float64",
            "radius",
            1,
            p.radius.iter().map(|r| format!("{r:e}")),
        );
        data_array(s, "Float64", "velocity", 3, p.vel.iter().map(vec3));
        data_array(
            s,
            "Float64",
            "angular_velocity",
            3,
            p.ang_vel.iter().map(vec3),
        );
        data_array(s, "Int64", "id", 1, (0..p.len()).map(|i| i.to_string()));
        s.push_str("</PointData>\n");
    })
}

/// The live interactions: a line from the first sphere to the image of the second, with the
/// forces on the first sphere, the gap, the contact flag and the ids.
pub fn interactions_vtu(sim: &Simulation, time: f64) -> String {
    let p = &sim.particles;
    let at = drawn_at(sim);
    let pairs: Vec<_> = sim.live_pairs().collect();
    let mut points = Vec::with_capacity(2 * pairs.len());
    for (it, _) in &pairs {
        let (i, j) = (it.i as usize, it.j as usize);
        let a = at(&p.pos[i]);
        let branch = p.pos[j] + sim.cell.shift_pos(&it.cell_dist) - p.pos[i];
        points.push(a);
        points.push(a + branch);
    }
    unstructured_grid(time, &points, VTK_LINE, 2, &|s| {
        s.push_str("<CellData Vectors=\"normal_force\">\n");
        type Of = fn(&crate::law::PairObservables) -> Vec3;
        let forces: [(&str, Of); 5] = [
            ("normal_force", |o| o.normal_force),
            ("normal_contact_force", |o| o.normal_contact_force),
            ("normal_lubrication_force", |o| o.normal_lubrication_force),
            ("shear_contact_force", |o| o.shear_contact_force),
            ("shear_lubrication_force", |o| o.shear_lubrication_force),
        ];
        for (name, of) in forces {
            data_array(
                s,
                "Float64",
                name,
                3,
                pairs.iter().map(|(_, o)| vec3(&of(o))),
            );
        }
        data_array(
            s,
            "Float64",
            "shear_force",
            3,
            pairs.iter().map(|(it, _)| vec3(&it.state.shear_force)),
        );
        data_array(
            s,
            "Float64",
            "u",
            1,
            pairs.iter().map(|(it, _)| format!("{:e}", it.state.u)),
        );
        data_array(
            s,
            "UInt8",
            "contact",
            1,
            pairs
                .iter()
                .map(|(it, _)| (it.state.contact as u8).to_string()),
        );
        data_array(
            s,
            "Int64",
            "ids",
            2,
            pairs.iter().map(|(it, _)| format!("{} {}", it.i, it.j)),
        );
        s.push_str("</CellData>\n");
    })
}

/// The periodic cell: the hexahedron spanned by the columns of h from the origin.
pub fn cell_vtu(sim: &Simulation, time: f64) -> String {
    let h = sim.cell.h;
    let (a, b, c) = (
        h.column(0).into_owned(),
        h.column(1).into_owned(),
        h.column(2).into_owned(),
    );
    let o = Vec3::zeros();
    // VTK's hexahedron order: the bottom face counter-clockwise, then the top face.
    let corners = [o, a, a + b, b, c, a + c, a + b + c, b + c];
    unstructured_grid(time, &corners, VTK_HEXAHEDRON, 8, &|_| {})
}

/// A ParaView collection of the frames of `what`.
fn pvd(what: &str, frames: &[(u64, f64)]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n",
    );
    for (step, time) in frames {
        writeln!(
            s,
            "<DataSet timestep=\"{time:e}\" file=\"{what}_{step:09}.vtu\"/>"
        )
        .expect("string");
    }
    s.push_str("</Collection>\n</VTKFile>\n");
    s
}
