//! Animations sharing one cache: a short fly-through of the Cornell box, incremental
//! (frame k from frame k − 1's cache) and with a prepass every n-th frame, against
//! independent frames; and camera path files.

use irradiance_cache_tracer::image::Image;
use irradiance_cache_tracer::light::LightSelection;
use irradiance_cache_tracer::render::{
    CameraPath, FrameCache, FramesError, IntegratorKind, RenderSettings, render_frames,
};
use irradiance_cache_tracer::scene::Scene;
use irradiance_cache_tracer::scene::procedural::{CORNELL_CAMERA, cornell};

const SIZE: u32 = 24;
const MOVING: u32 = 5;
const HOLD: u32 = 2;

struct Frames {
    added: Vec<usize>,
    inserts: Vec<u64>,
    images: Vec<Image>,
    indirect: Vec<Image>,
    last_cache_len: usize,
}

fn frames(mode: FrameCache) -> Frames {
    let scene = Scene::build(
        cornell().expect("cornell-box.obj loads"),
        LightSelection::Power,
    );
    let path = CameraPath::flythrough(CORNELL_CAMERA, MOVING, HOLD);
    let mut s = RenderSettings::new(IntegratorKind::IrradianceCache);
    s.spp = 1;
    s.light_samples = 32;
    let mut out = Frames {
        added: Vec::new(),
        inserts: Vec::new(),
        images: Vec::new(),
        indirect: Vec::new(),
        last_cache_len: 0,
    };
    let (_, cache) = render_frames(
        &scene,
        &path,
        (SIZE, SIZE),
        &s,
        (mode, None),
        &mut |_, f| {
            out.added.push(f.records_added);
            let stats = f.output.image_pass_stats.expect("image pass stats");
            out.inserts.push(stats.inserts);
            out.images.push(f.output.image.clone());
            out.indirect.push(f.output.indirect.clone());
        },
    )
    .expect("renders");
    out.last_cache_len = cache.map_or(0, |c| c.len());
    out
}

#[test]
fn incremental_frames_add_only_what_they_miss() {
    let independent = frames(FrameCache::Independent);
    let incremental = frames(FrameCache::Incremental);
    let n = (MOVING + HOLD) as usize;
    assert_eq!(incremental.added.len(), n);
    // The first frame is the same render either way.
    assert_eq!(incremental.added[0], independent.added[0]);
    assert!(incremental.images[0].rmse(&independent.images[0]) == 0.0);
    // The cache only grows: the last one holds every frame's additions.
    assert_eq!(
        incremental.added.iter().sum::<usize>(),
        incremental.last_cache_len
    );
    let later: usize = incremental.added[1..].iter().sum();
    let later_independent: usize = independent.added[1..].iter().sum();
    assert!(
        3 * later < later_independent,
        "incremental frames added {later} records, independent ones {later_independent}"
    );
    // On the static segment nothing is missing, and the indirect image does not change.
    for k in MOVING as usize..n {
        assert_eq!(incremental.added[k], 0, "static frame {k} added records");
        assert!(incremental.indirect[k].rmse(&incremental.indirect[k - 1]) == 0.0);
    }
    // The same picture: the means agree within 2 %.
    for k in 0..n {
        let ratio = incremental.images[k].mean() / independent.images[k].mean();
        assert!((ratio - 1.0).abs() < 0.02, "frame {k}: mean ratio {ratio}");
    }
}

#[test]
fn prepass_frames_are_read_only() {
    let prepass = frames(FrameCache::PrepassEvery(3));
    let independent = frames(FrameCache::Independent);
    assert!(prepass.added.iter().all(|&a| a == 0), "{:?}", prepass.added);
    assert!(
        prepass.inserts.iter().all(|&i| i == 0),
        "{:?}",
        prepass.inserts
    );
    assert!(prepass.last_cache_len > 0);
    for (k, (a, b)) in prepass.images.iter().zip(&independent.images).enumerate() {
        assert_eq!(a.non_finite_count(), 0);
        let ratio = a.mean() / b.mean();
        assert!((ratio - 1.0).abs() < 0.02, "frame {k}: mean ratio {ratio}");
    }
    let scene = Scene::build(cornell().expect("loads"), LightSelection::Power);
    let path = CameraPath::flythrough(CORNELL_CAMERA, 2, 0);
    let s = RenderSettings::new(IntegratorKind::IrradianceCache);
    let zero = render_frames(
        &scene,
        &path,
        (8, 8),
        &s,
        (FrameCache::PrepassEvery(0), None),
        &mut |_, _| {},
    );
    assert!(matches!(zero, Err(FramesError::ZeroStride)));
}

#[test]
fn camera_path_files_parse_or_name_the_line() {
    let text = "# eye, target\n278 273 -800  278 273 0\n\n278,273,-700, 300,273,0 # closer\n";
    let path = CameraPath::parse(text, CORNELL_CAMERA).expect("parses");
    assert_eq!(path.poses.len(), 2);
    assert_eq!(path.poses[1].eye.z, -700.0);
    assert_eq!(path.poses[1].target.x, 300.0);
    assert_eq!(path.poses[1].fov_degrees, CORNELL_CAMERA.fov_degrees);
    for (bad, line) in [
        ("1 2 3 4 5 6\n1 2 3\n", 2),
        ("1 2 x 4 5 6", 1),
        ("1 1 1 1 1 1", 1),
    ] {
        match CameraPath::parse(bad, CORNELL_CAMERA) {
            Err(FramesError::PathSyntax { line: l, .. }) => assert_eq!(l, line, "{bad}"),
            other => panic!("{bad}: {other:?}"),
        }
    }
    assert!(matches!(
        CameraPath::parse("# nothing\n", CORNELL_CAMERA),
        Err(FramesError::NoFrames)
    ));
}
