//! The scene file's parser: what it reads and what it refuses.
use super::*;

#[test]
fn a_deep_arrays_error_is_cut_to_an_excerpt() {
    let text = format!("environment = {}1{}\n", "[".repeat(20_000), "]".repeat(19_999));
    let e = parse(&text, Path::new(".")).unwrap_err();
    assert!(e.len() < 2_000, "{} bytes of error", e.len());
    assert!(e.lines().all(|l| l.chars().count() <= MAX_ERROR_LINE + 4), "{e}");
}

#[cfg(unix)]
#[test]
fn devices_pipes_and_oversized_files_are_refused_without_reading_them_whole() {
    let e = load(Path::new("/dev/zero")).unwrap_err();
    assert!(e.message.contains("not a regular file"), "{e:?}");
    let tmp = tempfile::tempdir().unwrap();
    let fifo = tmp.path().join("scene.toml");
    if std::process::Command::new("mkfifo").arg(&fifo).status().is_ok_and(|s| s.success()) {
        // Opened without a writer: refused at once, not blocked on.
        let e = load(&fifo).unwrap_err();
        assert!(e.message.contains("not a regular file"), "{e:?}");
    } else {
        envmap_testkit::skip::skip("mkfifo is not available: the FIFO part did not run");
    }
    let big = tmp.path().join("big.toml");
    std::fs::write(&big, "# ".repeat(MAX_BYTES as usize)).unwrap();
    let e = load(&big).unwrap_err();
    assert!(e.message.contains("too large"), "{e:?}");
    let bad = tmp.path().join("bad.toml");
    std::fs::write(&bad, [0xff, 0xfe, b'\n']).unwrap();
    assert!(load(&bad).unwrap_err().message.contains("UTF-8"));
}

#[test]
fn a_scene_of_several_objects_reads_as_written() {
    let text = r#"
        environment = "faces/creek"
        [camera]
        yaw = 30.0
        distance = 8.0
        [dynamic]
        size = 128
        method = "exact"
        [[objects]]
        shape = "sphere"
        position = [-1.2, 0.0, 0.0]
        f0 = "metal"
        [[objects]]
        shape = "sphere"
        position = [1.2, 0.0, 0.0]
        scale = 0.8
        f0 = 0.04
        base_color = [0.8, 0.05, 0.05]
        [[objects]]
        shape = "plane"
        position = [0.0, -1.0, 0.0]
        scale = [6.0, 1.0, 6.0]
        rotation = [0.0, 90.0, 0.0]
        roughness = 0.4
    "#;
    let f = parse(text, Path::new("/scenes")).unwrap();
    let s = &f.scene;
    assert_eq!(s.object.unwrap().transform.translation, Vec3::new(-1.2, 0.0, 0.0));
    assert_eq!(s.material.f0, F0::METAL);
    assert_eq!(s.props.len(), 2);
    assert_eq!(s.props[0].material.f0.get(), 0.04);
    assert_eq!(s.props[0].material.base_color, Vec3::new(0.8, 0.05, 0.05));
    assert_eq!(s.props[0].object.transform.scale, Vec3::splat(0.8));
    assert_eq!(s.props[1].object.shape, Shape::Plane);
    assert_eq!(s.props[1].object.transform.scale, Vec3::new(6.0, 1.0, 6.0));
    let turned = s.props[1].object.transform.rotation * Vec3::X;
    assert!((turned - Vec3::NEG_Z).length() < 1e-5, "{turned}");
    assert_eq!(s.props[1].material.roughness, 0.4);
    assert!(s.dynamic.on && s.dynamic.size == 128 && s.exact_reflections());
    let cam = f.camera.unwrap();
    assert_eq!((cam.yaw_deg, cam.distance), (30.0, 8.0));
    assert_eq!(f.environment.as_deref(), Some("/scenes/faces/creek"));
    assert_eq!(f.model, None);
}

#[test]
fn clear_materials_read_as_on_the_command_line() {
    let text = r#"
        [[objects]]
        shape = "sphere"
        material = "glass"
        [[objects]]
        shape = "cube"
        ior = 1.33
        exact_fresnel = true
        attenuation = { color = [0.3, 0.7, 0.9], distance = 2.0 }
        [[objects]]
        shape = "sphere"
        material = "diamond"
        thin = true
        thickness = 0.05
        transmission = 0.5
    "#;
    let s = parse(text, Path::new(".")).unwrap().scene;
    let glass = s.material.transmission;
    assert!(glass.is_on() && glass.ior == 1.5, "{glass:?}");
    let water = s.props[0].material.transmission;
    assert_eq!((water.weight, water.ior, water.exact_fresnel), (1.0, 1.33, true));
    assert_eq!((water.attenuation_color, water.attenuation_distance), (Vec3::new(0.3, 0.7, 0.9), Some(2.0)));
    let shell = s.props[1].material.transmission;
    assert_eq!((shell.ior, shell.thin_walled, shell.thickness, shell.weight), (2.42, true, 0.05, 0.5));
    let err = |text: &str| parse(text, Path::new(".")).unwrap_err();
    assert!(err("[[objects]]\nshape = \"sphere\"\nmaterial = \"jade\"").contains("jade"));
    assert!(err("[[objects]]\nshape = \"sphere\"\nior = 9.0").contains("IOR"));
    assert!(err("[[objects]]\nshape = \"plane\"\nmaterial = \"glass\"").contains("transmission"));
}

#[test]
fn mistakes_are_named() {
    let err = |text: &str| parse(text, Path::new(".")).unwrap_err();
    assert!(err("[[objects]]\nshape = \"teapot\"").contains("teapot"));
    let e = err("[[objects]]\nshape = \"sphere\"\nroughnes = 0.3");
    assert!(e.contains("roughnes"), "{e}");
    let e = err("[[objects]]\nshape = \"sphere\"\nf0 = 3.0");
    assert!(e.contains("object 1") && e.contains("F0"), "{e}");
    let e = err("[[objects]]\nshape = \"sphere\"\n[[objects]]\nshape = \"model\"\nmodel = \"a.glb\"");
    assert!(e.contains("object 2") && e.contains("first object"), "{e}");
    assert!(err("[[objects]]\nshape = \"model\"").contains("model = "));
    assert!(err("[[objects]]\nshape = \"cube\"\nscale = 0.0").contains("scale"));
    assert!(err("[light]\ndirection = [0.0, 0.0, 0.0]").contains("light"));
    assert!(err("[dynamic]\nsize = 1").contains("dynamic cube size"));
    assert!(err("[dynamic]\nmethod = \"mirror\"").contains("cube, exact"));
    assert!(err("[camera]\ndistance = -2.0").contains("camera"));
    assert!(err("objects = 3").contains("objects"));
    // A model first is fine, resolved against the file's folder.
    let f = parse("[[objects]]\nshape = \"model\"\nmodel = \"m/fox.glb\"", Path::new("/s")).unwrap();
    assert_eq!(f.model, Some(PathBuf::from("/s/m/fox.glb")));
    assert!(f.scene.material.f0_from_model);
    // No objects: the sky alone.
    assert_eq!(parse("", Path::new(".")).unwrap().scene.object, None);
}

#[test]
fn probes_read_as_written_and_their_mistakes_are_named_with_the_key() {
    let text = r#"
        [[probes]]
        position = [-2.0, 1.5, 0.0]
        proxy = [[-4.0, 0.0, -2.0], [0.0, 3.0, 2.0]]
        influence = [[-4.0, 0.0, -2.0], [0.5, 3.0, 2.0]]
        blend = [0.5, 0.0, 0.25]
        importance = 2
        cube = "baked/left.ktx2"
        parallax = "depth"
        [[probes]]
        position = [2.0, 1.5, 0.0]
        proxy = [[0.0, 0.0, -2.0], [4.0, 3.0, 2.0]]
    "#;
    let s = parse(text, Path::new("/s")).unwrap().scene;
    assert_eq!(s.probes.len(), 2);
    let (a, b) = (&s.probes[0], &s.probes[1]);
    assert_eq!(a.influence[1], Vec3::new(0.5, 3.0, 2.0));
    assert_eq!((a.blend, a.importance), (Vec3::new(0.5, 0.0, 0.25), 2));
    assert_eq!(a.cube.as_deref(), Some(Path::new("/s/baked/left.ktx2")));
    // The influence box defaults to the proxy box, the blend to a hard edge.
    assert_eq!((b.influence, b.blend, b.importance, b.cube.clone()), (b.proxy, Vec3::ZERO, 0, None));
    // Searched by the bake's distances where asked; box-projected by default.
    assert_eq!((a.parallax, b.parallax), (crate::Parallax::Depth, crate::Parallax::Box));
    let err = |text: &str| parse(text, Path::new(".")).unwrap_err();
    let probe = |rest: &str| format!("[[probes]]\nposition = [0.0, 1.0, 0.0]\n{rest}");
    let e = err(&probe("proxy = [[-1.0, 0.0, -1.0], [1.0, 2.0, 1.0]]\nimportanc = 1"));
    assert!(e.contains("importanc"), "{e}");
    let e = err(&probe("proxy = [[1.0, 0.0, -1.0], [-1.0, 2.0, 1.0]]"));
    assert!(e.contains("probe 1: proxy") && e.contains("inverted"), "{e}");
    let e = err(&probe("proxy = [[-1.0, 0.0, -1.0], [1.0, 0.0, 1.0]]"));
    assert!(e.contains("probe 1: proxy") && e.contains("empty"), "{e}");
    let e = err(&probe("proxy = [[-1.0, 2.0, -1.0], [1.0, 3.0, 1.0]]"));
    assert!(e.contains("probe 1: position") && e.contains("inside the proxy box"), "{e}");
    let e = err(&probe(
        "proxy = [[-1.0, 0.0, -1.0], [1.0, 2.0, 1.0]]\ninfluence = [[0.0, 0.0, 0.0], [0.0, 1.0, 1.0]]",
    ));
    assert!(e.contains("probe 1: influence"), "{e}");
    let e = err(&probe("proxy = [[-1.0, 0.0, -1.0], [1.0, 2.0, 1.0]]\nblend = -0.5"));
    assert!(e.contains("probe 1: blend"), "{e}");
    let e = err(&probe("proxy = [[-1.0, 0.0, -1.0], [1.0, 2.0, 1.0]]\nparallax = \"deep\""));
    assert!(e.contains("probe 1") && e.contains("parallax") && e.contains("deep"), "{e}");
    let e = err(&probe("influence = [[-1.0, 0.0, -1.0], [1.0, 2.0, 1.0]]"));
    assert!(e.contains("proxy"), "{e}");
    let ok = probe("proxy = [[-1.0, 0.0, -1.0], [1.0, 2.0, 1.0]]\n");
    let e = err(&format!("{ok}[dynamic]\non = true"));
    assert!(e.contains("probes") && e.contains("dynamic"), "{e}");
    let e = err(&ok.repeat(5));
    assert!(e.contains("at most 4"), "{e}");
}

#[test]
fn files_are_checked_before_they_are_read() {
    let dir = tempfile::tempdir().unwrap();
    let big = dir.path().join("big.toml");
    std::fs::write(&big, vec![b'#'; (MAX_BYTES + 1) as usize]).unwrap();
    let e = load(&big).unwrap_err().to_string();
    assert!(e.contains("big.toml") && e.contains("too large"), "{e}");
    let e = load(&dir.path().join("missing.toml")).unwrap_err().to_string();
    assert!(e.contains("missing.toml") && e.contains("cannot read"), "{e}");
    let bad = dir.path().join("bad.toml");
    std::fs::write(&bad, "[[objects]\n").unwrap();
    let e = load(&bad).unwrap_err().to_string();
    assert!(e.contains("bad.toml") && e.contains("line 1"), "{e}");
}

#[test]
fn models_after_the_first_are_placed_with_it_and_take_no_material_keys() {
    let text = "[[objects]]\nshape = \"model\"\nmodel = \"rooms.glb\"\n\
                [[objects]]\nshape = \"sphere\"\n\
                [[objects]]\nshape = \"model\"\nmodel = \"m/fox.glb\"\nposition = [2.0, 0.0, 1.0]\nscale = 0.5\n";
    let f = parse(text, Path::new("/s")).unwrap();
    assert_eq!(f.model, Some(PathBuf::from("/s/rooms.glb")));
    assert_eq!(f.more_models.len(), 1);
    let placed = &f.more_models[0];
    assert_eq!(placed.path, PathBuf::from("/s/m/fox.glb"));
    assert_eq!(
        (placed.transform.translation, placed.transform.scale),
        (Vec3::new(2.0, 0.0, 1.0), Vec3::splat(0.5))
    );
    // Not a prop: the sphere is the only one.
    assert_eq!(f.scene.props.len(), 1);
    let err = |text: &str| parse(text, Path::new(".")).unwrap_err();
    let e = err(&format!("{text}roughness = 0.2\n"));
    assert!(e.contains("object 3") && e.contains("roughness") && e.contains("glTF"), "{e}");
    let e = err(&format!("{text}moves = true\n"));
    assert!(e.contains("object 3") && e.contains("moves"), "{e}");
}
