//! Issue 12, from review: a scene at the edge of the scene-scale range must not only load but
//! render. A unit box at y = 1e6 (the largest coordinate the loader takes) and a spot light
//! beside it once loaded and then failed in `World::new`, because placed meshes were held to
//! the loader's ±1e6 instead of the world's bound (geometry::MAX_WORLD_COORDINATE).

use crepuscular_cpu::{AnalyticOptions, World, analytic};

#[test]
fn a_scene_at_the_edge_of_the_range_renders() {
    let text = "[camera]\nposition = [0, 999990, 10]\nlook_at = [0, 1000000, 0]\n\
                [medium]\nkt = [0.1, 0.1, 0.1]\n\
                [[lights]]\ntype = \"spot\"\nposition = [0, 1000000, 4]\nintensity = [5, 5, 5]\n\
                direction = [0, 0, -1]\ncone_angle = 30\n\
                [[objects]]\nbox = { size = [1, 1, 1] }\ntranslation = [0, 1e6, 0]\n";
    let scene = scene::Scene::from_toml_str(text, "edge.toml").unwrap();
    let world = World::try_new(&scene.frame(0.0)).expect("the edge of the range renders");
    let (image, _) = analytic::render(&world, 16, 12, &AnalyticOptions::default());
    assert!(
        image
            .rgb
            .iter()
            .flatten()
            .all(|v| v.is_finite() && *v >= 0.0)
    );
    assert!(
        image.rgb.iter().flatten().any(|v| *v > 0.0),
        "the fog is lit"
    );
}
