//! Radial sets: wedges around an axis. The start plane splits a cell into two halves; each
//! half is cut by the wedge planes inside it, one single-plane family cut at a time; for an
//! odd wedge count the wedge opposite the start comes out of both halves and is joined again
//! across the start plane's cap ([`crate::merge::join_across_cap`]), that cap's
//! [`CapInfo`] reduced to what is left of it. Wedge `k` lies between the angles
//! `θ0 + 360°·k/n` and `θ0 + 360°·(k + 1)/n`.
//!
//! Guarantee: the wedges of a closed cell are closed, or (odd counts, without `allow_open`)
//! the joined wedge is refused with [`CutError::Cap`]. Complexity: about n/4 passes over the
//! cell's triangles for n wedges (each plane cuts what is left of its half).

use crate::cap;
use crate::engine::{cut_family, CapNames, Work};
use crate::error::CutError;
use crate::merge;
use crate::observe::Watch;
use crate::options::CutOptions;
use crate::origin::{FaceOrigin, OriginCode};
use crate::pieces::CapInfo;
use crate::spec::RadialFan;
use crate::surface::{PlaneFamily, Side};
use crate::warning::CutWarning;
use tessera_mesh::Mesh;

/// New cells, caps and warnings of one radial step.
type RadialOut = (Vec<Work>, Vec<CapInfo>, Vec<CutWarning>);

/// A radial set's step on one cell: the start plane halves the cell, each half is cut by
/// the wedge planes inside it one at a time, and for an odd count the wedge opposite the
/// start is joined again ([`join_odd_wedge`]). Returns the wedges (the family's cell index
/// appended), caps and open-loop warnings.
#[allow(clippy::too_many_arguments)]
pub(crate) fn cut_radial(
    mesh: &Mesh,
    origins: Option<&[OriginCode]>,
    cells: &[u32],
    fan: &RadialFan,
    set: usize,
    plane_base: u32,
    opts: &CutOptions,
    watch: &Watch<'_>,
) -> Result<RadialOut, CutError> {
    let allow_open = opts.allow_open;
    let chord = opts.chord_tolerance;
    let set16 = set as u16;
    let n = fan.count;
    let mut caps = Vec::new();
    let mut warns = Vec::new();
    let mut out = Vec::new();
    let one = |m: &Mesh,
               o: Option<&[OriginCode]>,
               j: u32,
               caps: &mut Vec<CapInfo>,
               warns: &mut Vec<CutWarning>|
     -> Result<(Option<Work>, Option<Work>), CutError> {
        let fam = PlaneFamily::single(fan.plane(j));
        let ids = [j + plane_base];
        let names = CapNames {
            set: set16,
            plane_ids: &ids,
            chord,
            max_triangles: opts.max_curved_triangles,
            watch,
        };
        let r = cut_family(m, o, cells, &fam, &names, allow_open)?;
        caps.extend(r.caps);
        warns.extend(CutWarning::open_loops(set, r.open, &ids));
        let mut it = r.slabs.into_iter();
        let neg = it.next().flatten();
        let pos = it.next().flatten();
        Ok((neg, pos))
    };
    let (b, a) = one(mesh, origins, 0, &mut caps, &mut warns)?;
    let wedge = |w: Work, k: u32, out: &mut Vec<Work>| {
        let mut w = w;
        w.cells = cells.to_vec();
        w.cells.push(k);
        out.push(w);
    };
    // half A: angles (θ0, θ0 + 180°): wedges 0 .. ⌈n/2⌉ − 1
    // half B: angles (θ0 + 180°, θ0 + 360°): wedges ⌊n/2⌋ .. n − 1
    // (for odd n, wedge ⌊n/2⌋ straddles θ0 + 180° and comes out of both halves)
    for (half, first, last) in [(a, 1, n.div_ceil(2)), (b, n / 2 + 1, n)] {
        let mut rem = half;
        for j in first..last {
            let Some(r) = rem.take() else { break };
            let (neg, pos) = one(&r.mesh, Some(&r.origins), j, &mut caps, &mut warns)?;
            if let Some(nw) = neg {
                wedge(nw, j - 1, &mut out);
            }
            rem = pos;
        }
        if let Some(r) = rem {
            wedge(r, last - 1, &mut out);
        }
    }
    if n % 2 == 1 {
        join_odd_wedge(&mut out, &mut caps, fan, set, plane_base, allow_open)?;
    }
    Ok((out, caps, warns))
}

/// Odd radial counts: joins the two halves of the wedge opposite the start angle (the last
/// wedge of half A and the first of half B, see [`cut_radial`]) across the start plane's cap,
/// and reduces that cap's [`CapInfo`] to what is left of it (the half-plane at the start
/// angle). With `allow_open` unset, a joined wedge that is not closed is refused.
fn join_odd_wedge(
    out: &mut Vec<Work>,
    caps: &mut Vec<CapInfo>,
    fan: &RadialFan,
    set: usize,
    plane_base: u32,
    allow_open: bool,
) -> Result<(), CutError> {
    let m = fan.count / 2;
    let plane = plane_base;
    let code = |side| {
        OriginCode::pack(FaceOrigin::Cap {
            set: set as u16,
            plane,
            side,
        })
    };
    let halves: Vec<usize> = (0..out.len())
        .filter(|&i| out[i].cells.last() == Some(&m))
        .collect();
    if let [i, j] = halves[..] {
        let b = out.remove(j);
        let a = out.remove(i);
        let (pos, neg) = (code(Side::Positive), code(Side::Negative));
        // the seam along the axis counts as the positive side's (it has rounding area)
        let w = merge::join_across_cap(a, b, pos, neg, fan.axis, pos);
        if !allow_open {
            if let Err(e) = tessera_mesh::topology::check_closed(&w.mesh) {
                return Err(CutError::Cap {
                    set,
                    plane,
                    kind: cap::CapFailureKind::Other,
                    message: format!(
                        "the two halves of wedge {m} (an odd wedge count) do not join into a \
                         closed piece ({e}); use an even count or another start angle"
                    ),
                    at: Vec::new(),
                });
            }
        }
        out.insert(i, w);
    }
    // What is left of the start plane's cap, seen from its negative side.
    let neg = code(Side::Negative);
    let mut area = 0.0;
    let mut triangles = 0;
    let mut loops = Vec::new();
    for w in out.iter() {
        let mut edges = Vec::new();
        for (f, o) in w.origins.iter().enumerate() {
            if *o == neg {
                let t = w.mesh.triangles[f];
                area += w.mesh.triangle_area(f);
                triangles += 1;
                // the surface runs against the cap: its boundary reversed
                edges.extend([(t[1], t[0]), (t[2], t[1]), (t[0], t[2])]);
            }
        }
        for l in cap::chain_loops(&edges).closed {
            loops.push(l.iter().map(|&v| w.mesh.positions[v as usize]).collect());
        }
    }
    if let Some(k) = caps.iter().position(|c| c.set == set && c.plane == plane) {
        if triangles == 0 {
            caps.remove(k);
        } else {
            let c = &mut caps[k];
            c.area = area;
            c.triangles = triangles;
            c.loops = loops;
        }
    }
    Ok(())
}
