//! Integration tests of tessera-render: one binary, topic modules.

mod common;

mod helpers {
    use tessera_render::Image;

    /// True when `c` is `base` scaled by some brightness (same hue, within rounding).
    pub fn is_shade_of(c: [u8; 4], base: [u8; 3]) -> bool {
        let k = f64::from(c[0].max(c[1]).max(c[2])) / f64::from(base[0].max(base[1]).max(base[2]));
        if !(0.2..=1.4).contains(&k) || c[3] != 255 {
            return false;
        }
        (0..3).all(|i| (f64::from(c[i]) - k * f64::from(base[i])).abs() <= 0.12 * 255.0)
    }

    pub fn count(img: &Image, f: impl Fn([u8; 4]) -> bool) -> usize {
        img.rgba
            .chunks_exact(4)
            .filter(|p| f([p[0], p[1], p[2], p[3]]))
            .count()
    }

    pub fn px(img: &Image, x: u32, y: u32) -> [u8; 4] {
        img.pixel(x, y)
            .unwrap_or_else(|| panic!("({x}, {y}) outside"))
    }
}

mod coverage {
    use super::common::cuboid;
    use super::helpers::*;
    use tessera_render::view::FIT_MARGIN;
    use tessera_render::{render, RenderOptions, SceneObject, View};

    #[test]
    fn cube_from_the_top_covers_the_expected_square() {
        let (w, h) = (200u32, 160u32);
        let cube = cuboid([0.0; 3], [10.0; 3]);
        let color = [200, 60, 40];
        let opts = RenderOptions {
            width: w,
            height: h,
            view: View::Top,
            ..Default::default()
        };
        let bg = opts.background;
        let img = render(&[SceneObject::new(&cube, color)], &opts).unwrap();
        // The square is fitted into the image minus the margin, centred.
        let margin = FIT_MARGIN * f64::from(w.min(h));
        let side = (f64::from(w) - 2.0 * margin).min(f64::from(h) - 2.0 * margin);
        let (x0, x1) = (
            f64::from(w) / 2.0 - side / 2.0,
            f64::from(w) / 2.0 + side / 2.0,
        );
        let (y0, y1) = (
            f64::from(h) / 2.0 - side / 2.0,
            f64::from(h) / 2.0 + side / 2.0,
        );
        let mut inside = 0;
        for y in 0..h {
            for x in 0..w {
                let (cx, cy) = (f64::from(x) + 0.5, f64::from(y) + 0.5);
                let p = px(&img, x, y);
                if cx > x0 + 2.0 && cx < x1 - 2.0 && cy > y0 + 2.0 && cy < y1 - 2.0 {
                    assert!(is_shade_of(p, color), "({x}, {y}) = {p:?}");
                    inside += 1;
                } else if cx < x0 - 2.0 || cx > x1 + 2.0 || cy < y0 - 2.0 || cy > y1 + 2.0 {
                    assert_eq!(p, bg, "({x}, {y})");
                }
            }
        }
        assert!(inside > 100);
        // The top face is flat: one colour all over.
        assert_eq!(px(&img, 60, 60), px(&img, 140, 100));
    }

    #[test]
    fn colours_of_two_objects_appear_and_background_elsewhere() {
        let a = cuboid([0.0, 0.0, 0.0], [10.0; 3]);
        let b = cuboid([30.0, 0.0, 0.0], [10.0; 3]);
        let (red, blue) = ([220, 40, 40], [40, 60, 220]);
        let opts = RenderOptions {
            width: 480,
            height: 240,
            ..Default::default()
        };
        let img = render(
            &[SceneObject::new(&a, red), SceneObject::new(&b, blue)],
            &opts,
        )
        .unwrap();
        let reds = count(&img, |p| is_shade_of(p, red));
        let blues = count(&img, |p| is_shade_of(p, blue));
        assert!(reds > 500 && blues > 500, "{reds} {blues}");
        // Same-size cubes: about as much of each (up to pixel-grid alignment at the edges).
        assert!(
            (reds as f64 / blues as f64 - 1.0).abs() < 0.15,
            "{reds} {blues}"
        );
        for (x, y) in [(0, 0), (479, 0), (0, 239), (479, 239), (240, 5)] {
            assert_eq!(px(&img, x, y), opts.background);
        }
    }

    #[test]
    fn transparent_background_stays_transparent() {
        let a = cuboid([0.0; 3], [10.0; 3]);
        let opts = RenderOptions {
            width: 64,
            height: 64,
            background: [0, 0, 0, 0],
            supersample: 2,
            ..Default::default()
        };
        let img = render(&[SceneObject::new(&a, [10, 200, 10])], &opts).unwrap();
        assert_eq!(px(&img, 0, 0), [0, 0, 0, 0]);
        assert_eq!(px(&img, 32, 32)[3], 255);
        // Edges are partially covered, not fringed with the background colour.
        let partial: Vec<[u8; 4]> = img
            .rgba
            .chunks_exact(4)
            .map(|p| [p[0], p[1], p[2], p[3]])
            .filter(|p| p[3] > 0 && p[3] < 255)
            .collect();
        assert!(!partial.is_empty());
    }

    #[test]
    fn supersampling_smooths_edges() {
        let a = cuboid([0.0; 3], [10.0; 3]);
        let obj = [SceneObject::new(&a, [200, 200, 40])];
        let base = RenderOptions {
            width: 120,
            height: 90,
            outlines: false,
            ..Default::default()
        };
        let distinct = |ss| {
            let img = render(
                &obj,
                &RenderOptions {
                    supersample: ss,
                    ..base.clone()
                },
            )
            .unwrap();
            assert_eq!((img.width, img.height), (120, 90));
            let mut c: Vec<[u8; 4]> = img
                .rgba
                .chunks_exact(4)
                .map(|p| [p[0], p[1], p[2], p[3]])
                .collect();
            c.sort_unstable();
            c.dedup();
            c.len()
        };
        // Flat shading without lines: background + 3 face colours; supersampling blends edges.
        assert_eq!(distinct(1), 4);
        assert!(distinct(2) > 10);
    }
}

mod views {
    use super::common::cuboid;
    use super::helpers::*;
    use tessera_render::{render, RenderOptions, SceneObject, View};

    /// Two cubes on the line `dir` through the origin: `near` at −dir·20, `far` at +dir·20.
    fn seen_first(view: View, dir: [f64; 3]) -> [u8; 4] {
        let near = cuboid(
            [
                -5.0 - dir[0] * 20.0,
                -5.0 - dir[1] * 20.0,
                -5.0 - dir[2] * 20.0,
            ],
            [10.0; 3],
        );
        let far = cuboid(
            [
                -5.0 + dir[0] * 20.0,
                -5.0 + dir[1] * 20.0,
                -5.0 + dir[2] * 20.0,
            ],
            [10.0; 3],
        );
        let opts = RenderOptions {
            width: 80,
            height: 80,
            view,
            outlines: false,
            ..Default::default()
        };
        // Far object first in the list: order must not matter, depth must.
        let img = render(
            &[
                SceneObject::new(&far, [0, 0, 250]),
                SceneObject::new(&near, [250, 0, 0]),
            ],
            &opts,
        )
        .unwrap();
        px(&img, 40, 40)
    }

    #[test]
    fn each_view_looks_along_its_documented_direction() {
        let red = [250, 0, 0];
        // (view, direction it looks along)
        for (view, look) in [
            (View::Front, [0.0, 1.0, 0.0]),
            (View::Back, [0.0, -1.0, 0.0]),
            (View::Top, [0.0, 0.0, -1.0]),
            (View::Bottom, [0.0, 0.0, 1.0]),
            (View::Left, [1.0, 0.0, 0.0]),
            (View::Right, [-1.0, 0.0, 0.0]),
        ] {
            let c = seen_first(view, look);
            assert!(is_shade_of(c, red), "{view:?} sees {c:?}");
        }
    }

    #[test]
    fn top_view_has_plus_y_up_and_front_view_has_z_up() {
        // A red cube at +Y / +Z and a blue one at −Y / −Z.
        let hi = cuboid([-5.0, 10.0, 10.0], [10.0; 3]);
        let lo = cuboid([-5.0, -20.0, -20.0], [10.0; 3]);
        let objs = [
            SceneObject::new(&hi, [250, 0, 0]),
            SceneObject::new(&lo, [0, 0, 250]),
        ];
        for view in [View::Top, View::Front] {
            let opts = RenderOptions {
                width: 60,
                height: 200,
                view,
                ..Default::default()
            };
            let img = render(&objs, &opts).unwrap();
            // Scan the centre column: red comes before blue from the top.
            let col: Vec<[u8; 4]> = (0..200).map(|y| px(&img, 30, y)).collect();
            let first_red = col.iter().position(|p| is_shade_of(*p, [250, 0, 0]));
            let first_blue = col.iter().position(|p| is_shade_of(*p, [0, 0, 250]));
            assert!(first_red.unwrap() < first_blue.unwrap(), "{view:?}");
        }
    }

    #[test]
    fn open_meshes_are_two_sided_and_back_faces_darker() {
        // One triangle facing +Z.
        let tri = tessera_mesh::Mesh::new(
            vec![[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [0.0, 10.0, 0.0]],
            vec![[0, 1, 2]],
        );
        let color = [200, 200, 200];
        let shot = |view| {
            let opts = RenderOptions {
                width: 100,
                height: 100,
                view,
                outlines: false,
                ..Default::default()
            };
            let img = render(&[SceneObject::new(&tri, color)], &opts).unwrap();
            // Inside the triangle near its right-angle corner in both views.
            let p = img
                .rgba
                .chunks_exact(4)
                .map(|p| [p[0], p[1], p[2], p[3]])
                .find(|p| *p != opts.background);
            p.unwrap()
        };
        let front = shot(View::Top);
        let back = shot(View::Bottom);
        assert!(is_shade_of(front, color) && is_shade_of(back, color));
        assert!(back[0] < front[0], "{back:?} vs {front:?}");
    }

    #[test]
    fn offsets_move_objects_for_exploded_views() {
        let a = cuboid([0.0; 3], [10.0; 3]);
        let b = cuboid([0.0, 0.0, 10.0], [10.0; 3]);
        let opts = RenderOptions {
            width: 100,
            height: 200,
            view: View::Front,
            ..Default::default()
        };
        let together = [
            SceneObject::new(&a, [250, 0, 0]),
            SceneObject::new(&b, [0, 0, 250]),
        ];
        let apart = [
            SceneObject::new(&a, [250, 0, 0]),
            SceneObject::new(&b, [0, 0, 250]).with_offset([0.0, 0.0, 10.0]),
        ];
        let t = render(&together, &opts).unwrap();
        let e = render(&apart, &opts).unwrap();
        // Exploded: a band of background between the two cubes in the centre column.
        let gap = |img: &tessera_render::Image| {
            let col: Vec<[u8; 4]> = (0..200).map(|y| px(img, 50, y)).collect();
            let lo = col
                .iter()
                .position(|p| is_shade_of(*p, [0, 0, 250]))
                .unwrap();
            let hi = col
                .iter()
                .rposition(|p| is_shade_of(*p, [250, 0, 0]))
                .unwrap();
            col[lo..hi]
                .iter()
                .filter(|p| **p == opts.background)
                .count()
        };
        assert_eq!(gap(&t), 0);
        assert!(gap(&e) > 20, "{}", gap(&e));
    }
}

mod outlines {
    use super::common::{cuboid, uv_sphere};
    use super::helpers::*;
    use tessera_render::shade::{CREASE_DARKEN, LINE_COLOR};
    use tessera_render::{render, RenderOptions, SceneObject, View};

    fn line(p: [u8; 4]) -> bool {
        p == [LINE_COLOR[0], LINE_COLOR[1], LINE_COLOR[2], 255]
    }

    #[test]
    fn silhouettes_and_piece_boundaries_get_lines_only_when_asked() {
        let a = cuboid([0.0; 3], [10.0; 3]);
        let b = cuboid([10.0, 0.0, 0.0], [10.0; 3]);
        let objs = [
            SceneObject::new(&a, [250, 0, 0]),
            SceneObject::new(&b, [0, 0, 250]),
        ];
        let opts = RenderOptions {
            width: 200,
            height: 120,
            view: View::Front,
            ..Default::default()
        };
        let on = render(&objs, &opts).unwrap();
        let off = render(
            &objs,
            &RenderOptions {
                outlines: false,
                ..opts.clone()
            },
        )
        .unwrap();
        assert_eq!(count(&off, line), 0);
        // The middle row crosses: background | line | red ... line | blue ... | line | background.
        let row: Vec<[u8; 4]> = (0..200).map(|x| px(&on, x, 60)).collect();
        let runs: Vec<bool> = row
            .windows(2)
            .filter(|w| w[0] != w[1])
            .map(|w| line(w[1]))
            .collect();
        assert!(runs.iter().filter(|l| **l).count() >= 3, "{row:?}");
        // The boundary between the touching cubes is marked.
        let mid = row
            .iter()
            .position(|p| is_shade_of(*p, [0, 0, 250]))
            .unwrap();
        assert!(line(row[mid - 1]), "{:?}", &row[mid - 3..mid + 2]);
    }

    #[test]
    fn smooth_surfaces_have_no_inner_lines_but_cube_edges_do() {
        let s = uv_sphere([0.0; 3], 10.0, 128, 64);
        let opts = RenderOptions {
            width: 160,
            height: 160,
            ..Default::default()
        };
        let img = render(&[SceneObject::new(&s, [200, 200, 200])], &opts).unwrap();
        // Inner disc (away from the silhouette): no line or crease pixels at all.
        for y in 40..120 {
            for x in 40..120 {
                let p = px(&img, x, y);
                assert!(
                    is_shade_of(p, [200, 200, 200]) && !line(p),
                    "({x},{y}) {p:?}"
                );
            }
        }
        // A cube in iso shows its three visible inner edges as crease lines: the face colour
        // darkened, and nowhere else inside the cube.
        let c = cuboid([0.0; 3], [10.0; 3]);
        let with = render(&[SceneObject::new(&c, [200, 200, 200])], &opts).unwrap();
        let without = render(
            &[SceneObject::new(&c, [200, 200, 200])],
            &RenderOptions {
                outlines: false,
                ..opts.clone()
            },
        )
        .unwrap();
        let mut creased = 0;
        for (a, b) in with.rgba.chunks_exact(4).zip(without.rgba.chunks_exact(4)) {
            if b != &opts.background[..] && a != b {
                creased += 1;
                let k = CREASE_DARKEN;
                for i in 0..3 {
                    assert_eq!(a[i], (f32::from(b[i]) * k) as u8);
                }
            }
        }
        // Three edges from the centre, each more than 40 px long at this size.
        assert!(creased > 120, "{creased}");
    }
}

mod labels {
    use super::common::cuboid;
    use super::helpers::*;
    use tessera_render::{render, RenderOptions, SceneObject};

    #[test]
    fn labels_change_pixels_only_when_enabled() {
        let a = cuboid([0.0; 3], [10.0; 3]);
        let opts = RenderOptions {
            width: 300,
            height: 200,
            ..Default::default()
        };
        let plain = render(&[SceneObject::new(&a, [40, 120, 200])], &opts).unwrap();
        let labelled_off = render(
            &[SceneObject::new(&a, [40, 120, 200]).with_label("12")],
            &opts,
        )
        .unwrap();
        assert_eq!(plain, labelled_off);
        let on = RenderOptions {
            labels: true,
            ..opts
        };
        let labelled = render(
            &[SceneObject::new(&a, [40, 120, 200]).with_label("12")],
            &on,
        )
        .unwrap();
        let differ = plain
            .rgba
            .chunks_exact(4)
            .zip(labelled.rgba.chunks_exact(4))
            .filter(|(a, b)| a != b)
            .count();
        assert!(differ > 100, "{differ}");
        // The label sits at the projected centre: the centre pixel is inside its box.
        let centre = px(&labelled, 150, 100);
        assert!(
            centre == [255, 255, 255, 255] || centre[0] < 80,
            "{centre:?}"
        );
        // Different text, different pixels.
        let other = render(
            &[SceneObject::new(&a, [40, 120, 200]).with_label("13")],
            &on,
        )
        .unwrap();
        assert_ne!(other, labelled);
        // No label set: same as plain.
        assert_eq!(
            render(&[SceneObject::new(&a, [40, 120, 200])], &on).unwrap(),
            plain
        );
    }
}

mod output {
    use super::common::{cuboid, sphere_band, PALETTE};
    use tessera_render::{render, Image, RenderOptions, SceneObject};

    fn scene_image(opts: &RenderOptions) -> Image {
        let bands: Vec<_> = (0..4)
            .map(|k| sphere_band([0.0; 3], 20.0, 64, 32, k * 8, k * 8 + 8))
            .collect();
        let cube = cuboid([25.0, -5.0, -5.0], [10.0; 3]);
        let mut objs: Vec<SceneObject> = bands
            .iter()
            .enumerate()
            .map(|(k, m)| {
                SceneObject::new(m, PALETTE[k])
                    .with_offset([0.0, 0.0, -(k as f64) * 4.0])
                    .with_label(format!("{}", k + 1))
            })
            .collect();
        objs.push(SceneObject::new(&cube, PALETTE[4]).with_label("cube"));
        render(&objs, opts).unwrap()
    }

    #[test]
    fn png_decodes_back_to_the_same_pixels() {
        let opts = RenderOptions {
            width: 173,
            height: 91,
            labels: true,
            ..Default::default()
        };
        let img = scene_image(&opts);
        let bytes = img.encode_png().unwrap();
        let decoder = png::Decoder::new(std::io::Cursor::new(&bytes));
        let mut reader = decoder.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!((info.width, info.height), (173, 91));
        assert_eq!(info.color_type, png::ColorType::Rgba);
        assert_eq!(info.bit_depth, png::BitDepth::Eight);
        assert_eq!(&buf[..info.buffer_size()], &img.rgba[..]);
        let mut written = Vec::new();
        img.write_png(&mut written).unwrap();
        assert_eq!(written, bytes);
    }

    #[test]
    fn output_is_deterministic_across_runs_and_thread_counts() {
        let opts = RenderOptions {
            width: 320,
            height: 240,
            labels: true,
            supersample: 2,
            ..Default::default()
        };
        let a = scene_image(&opts).encode_png().unwrap();
        let b = scene_image(&opts).encode_png().unwrap();
        assert_eq!(a, b);
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let c = one.install(|| scene_image(&opts).encode_png().unwrap());
        let three = rayon::ThreadPoolBuilder::new()
            .num_threads(3)
            .build()
            .unwrap();
        let d = three.install(|| scene_image(&opts).encode_png().unwrap());
        assert_eq!(a, c);
        assert_eq!(a, d);
    }
}

mod errors {
    use super::common::cuboid;
    use tessera_mesh::Mesh;
    use tessera_render::{render, RenderError, RenderOptions, SceneObject, View, MAX_SIDE};

    fn opts(width: u32, height: u32) -> RenderOptions {
        RenderOptions {
            width,
            height,
            ..Default::default()
        }
    }

    #[test]
    fn sizes_and_options_are_checked() {
        let c = cuboid([0.0; 3], [1.0; 3]);
        let s = [SceneObject::new(&c, [1, 2, 3])];
        assert_eq!(
            render(&s, &opts(0, 10)),
            Err(RenderError::ZeroSize {
                width: 0,
                height: 10
            })
        );
        assert_eq!(
            render(&s, &opts(MAX_SIDE + 1, 10)),
            Err(RenderError::TooLarge {
                width: MAX_SIDE + 1,
                height: 10,
                max: MAX_SIDE
            })
        );
        assert!(matches!(
            render(
                &s,
                &RenderOptions {
                    supersample: 4,
                    ..opts(MAX_SIDE, MAX_SIDE)
                }
            ),
            Err(RenderError::TooManySamples { .. })
        ));
        for bad in [0, 5] {
            assert_eq!(
                render(
                    &s,
                    &RenderOptions {
                        supersample: bad,
                        ..opts(10, 10)
                    }
                ),
                Err(RenderError::BadSupersample(bad))
            );
        }
        let nan_view = View::Custom {
            azimuth_deg: 0.0,
            elevation_deg: f64::INFINITY,
        };
        assert!(matches!(
            render(
                &s,
                &RenderOptions {
                    view: nan_view,
                    ..opts(10, 10)
                }
            ),
            Err(RenderError::BadAngles { .. })
        ));
    }

    #[test]
    fn bad_scenes_are_named() {
        let o = opts(32, 32);
        assert_eq!(render(&[], &o), Err(RenderError::EmptyScene));
        let empty = Mesh::default();
        assert_eq!(
            render(&[SceneObject::new(&empty, [0; 3])], &o),
            Err(RenderError::EmptyScene)
        );

        let good = cuboid([0.0; 3], [1.0; 3]);
        let mut nan = good.clone();
        nan.positions[3][1] = f64::NAN;
        assert!(matches!(
            render(
                &[
                    SceneObject::new(&good, [0; 3]),
                    SceneObject::new(&nan, [0; 3])
                ],
                &o
            ),
            Err(RenderError::NonFinite {
                object: 1,
                vertex: 3,
                ..
            })
        ));
        let mut bad_index = good.clone();
        bad_index.triangles[5][2] = 99;
        assert_eq!(
            render(&[SceneObject::new(&bad_index, [0; 3])], &o),
            Err(RenderError::BadIndex {
                object: 0,
                triangle: 5,
                index: 99,
                vertices: 8
            })
        );
        assert!(matches!(
            render(
                &[SceneObject::new(&good, [0; 3]).with_offset([0.0, f64::NAN, 0.0])],
                &o
            ),
            Err(RenderError::NonFiniteOffset { object: 0, .. })
        ));
        let mut huge = good.clone();
        huge.positions[0] = [-1.7e308, 0.0, 0.0];
        huge.positions[7] = [1.7e308, 1.7e308, 1.7e308];
        assert_eq!(
            render(&[SceneObject::new(&huge, [0; 3])], &o),
            Err(RenderError::UnboundedScene)
        );
    }

    #[test]
    fn degenerate_scenes_render_background_without_panicking() {
        // All vertices at one point: nothing visible, no error.
        let point = Mesh::new(vec![[1.0, 2.0, 3.0]; 3], vec![[0, 1, 2]]);
        let o = opts(16, 16);
        let img = render(&[SceneObject::new(&point, [255, 0, 0])], &o).unwrap();
        assert!(img.rgba.chunks_exact(4).all(|p| p == o.background));
        // A 1×1 image works.
        let c = cuboid([0.0; 3], [1.0; 3]);
        assert_eq!(
            render(&[SceneObject::new(&c, [9; 3])], &opts(1, 1))
                .unwrap()
                .rgba
                .len(),
            4
        );
    }
}

mod properties {
    use proptest::prelude::*;
    use tessera_mesh::Mesh;
    use tessera_render::{render, RenderOptions, SceneObject, View};

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

        /// Random triangle soups (including degenerate and huge-range ones) render to an image
        /// of the requested size, and again to the same bytes.
        #[test]
        fn random_soups_render(
            pts in prop::collection::vec(prop::array::uniform3(-1e3f64..1e3), 3..40),
            tris in prop::collection::vec(prop::array::uniform3(0u32..40), 1..60),
            w in 1u32..90, h in 1u32..90, ss in 1u32..3,
            az in -360.0f64..360.0, el in -90.0f64..90.0,
            outlines: bool,
        ) {
            let n = pts.len() as u32;
            let tris: Vec<[u32; 3]> = tris.into_iter().map(|t| t.map(|i| i % n)).collect();
            let m = Mesh::new(pts, tris);
            let opts = RenderOptions {
                width: w, height: h, supersample: ss, outlines, labels: true,
                view: View::Custom { azimuth_deg: az, elevation_deg: el },
                ..Default::default()
            };
            let objs = [SceneObject::new(&m, [10, 20, 30]).with_label("9#Az-")];
            let a = render(&objs, &opts).unwrap();
            prop_assert_eq!((a.width, a.height), (w, h));
            prop_assert_eq!(a.rgba.len() as u32, w * h * 4);
            let b = render(&objs, &opts).unwrap();
            prop_assert_eq!(a, b);
        }
    }
}

mod culling {
    use super::common::{sphere_band, uv_sphere};
    use tessera_render::{render, RenderOptions, SceneObject, View};

    /// Pixels that differ between two images of the same size.
    fn differing(a: &tessera_render::Image, b: &tessera_render::Image) -> usize {
        a.rgba
            .chunks_exact(4)
            .zip(b.rgba.chunks_exact(4))
            .filter(|(p, q)| p != q)
            .count()
    }

    #[test]
    fn closed_solids_look_the_same_without_their_back_faces() {
        // A sphere and an exploded stack of closed bands, from several views, supersampled or
        // not: skipping back faces changes nothing but ties at the silhouette. A wrong
        // front/back sign would draw the far half instead (every lit pixel different).
        let sphere = uv_sphere([0.0; 3], 20.0, 64, 33);
        let bands: Vec<_> = (0..4)
            .map(|k| sphere_band([0.0; 3], 20.0, 64, 33, k * 33 / 4, (k + 1) * 33 / 4))
            .collect();
        for view in [
            View::Iso,
            View::Front,
            View::Top,
            View::Custom {
                azimuth_deg: 200.0,
                elevation_deg: -30.0,
            },
        ] {
            for ss in [1, 2] {
                let opts = RenderOptions {
                    width: 240,
                    height: 180,
                    view,
                    supersample: ss,
                    ..Default::default()
                };
                let plain = render(&[SceneObject::new(&sphere, [200, 80, 40])], &opts).unwrap();
                let culled = render(
                    &[SceneObject::new(&sphere, [200, 80, 40]).with_closed(true)],
                    &opts,
                )
                .unwrap();
                let lit = plain
                    .rgba
                    .chunks_exact(4)
                    .filter(|p| p[..3] != opts.background[..3])
                    .count();
                let d = differing(&plain, &culled);
                assert!(lit > 5000, "{lit}");
                assert!(d * 200 < lit, "{view:?} ss{ss}: {d} of {lit} pixels differ");
                let objs = |closed: bool| -> Vec<SceneObject<'_>> {
                    bands
                        .iter()
                        .enumerate()
                        .map(|(k, m)| {
                            SceneObject::new(m, [40, 60 * k as u8, 200])
                                .with_offset([0.0, 0.0, 6.0 * k as f64])
                                .with_closed(closed)
                        })
                        .collect()
                };
                let (p, c) = (
                    render(&objs(false), &opts).unwrap(),
                    render(&objs(true), &opts).unwrap(),
                );
                let lit_bands = p
                    .rgba
                    .chunks_exact(4)
                    .filter(|q| q[..3] != opts.background[..3])
                    .count();
                let d = differing(&p, &c);
                assert!(lit_bands > 5000, "{lit_bands}");
                assert!(
                    d * 200 < lit_bands,
                    "bands {view:?} ss{ss}: {d} of {lit_bands} pixels differ"
                );
            }
        }
    }
}
