#!/usr/bin/env python3
"""Path-traced references for envmap's pictures, made by Mitsuba 3: the truth from outside.

    pip install mitsuba==3.9.1          # and, for its llvm_ad_rgb variant, Debian's libllvm19
    DRJIT_LIBLLVM_PATH=/usr/lib/x86_64-linux-gnu/libLLVM-19.so \\
        python3 scripts/mitsuba-references.py [--envmap target/release/envmap] [NAME...]

Each scene is an envmap scene file, tests/data/truth/scenes/NAME.toml, read here and by
envmap's own test (crates/envmap-render/tests/truth.rs), so that both sides draw the same
description. For each, this writes tests/data/truth/NAME.exr (half floats, linear
radiance, lossless PIZ; for a scene with objects, only the objects and a two-pixel
margin, the rest black: the skybox scenes hold the background) and NAME.json (the scene
file's FNV-1a hash, the camera, the sample count, the Mitsuba version and variant, and
the reference's own noise); a rough
metal also gets NAME-albedo.exr, the same view in a white world (radiance 1 everywhere),
whose pixels are Mitsuba's single-scattering directional albedo, so that the test can
divide out the energy a single-scattering path tracer loses at high roughness.

What is matched, and how:
- The environment: envmap's own panorama export of the cube map (`envmap convert ENV
  --layout panorama`), 4096 wide, lit by Mitsuba's `envmap` emitter turned a half turn about
  +Y (Mitsuba's lat-long map faces +X where envmap's centre column faces -Z, and runs the
  other way round; checked by the skybox scenes, which envmap's test holds to 1.5 codes).
- The camera: envmap's orbit camera rebuilt (eye, forward, up; the field of view across
  the shorter side), a box pixel filter.
- Materials: a mirror (F0 1) is Mitsuba's perfect `conductor`; a rough one `roughconductor`
  with GGX alpha = roughness squared; a clear solid `dielectric` (or `roughdielectric`)
  with its index; a thin shell `thindielectric`; absorption an interior `homogeneous`
  medium of albedo 0 (Beer-Lambert), traced by `volpath`. envmap's Phong term and its
  light play no part in these scenes (a mirror and a clear object reflect or transmit all
  of what they do not absorb), so nothing here approximates it.
"""

import argparse
import json
import math
import os
import subprocess
import sys
import tomllib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
TRUTH = os.path.join(ROOT, "tests", "data", "truth")
SCENES = os.path.join(TRUTH, "scenes")
WIDTH, HEIGHT = 256, 192
PANORAMA_WIDTH = 4096
MITSUBA = "3.9.1"
VARIANT = "llvm_ad_rgb"
PRESET_IORS = {"glass": 1.5, "water": 1.33, "diamond": 2.42}


def fnv1a64(data):
    """The 64-bit FNV-1a hash of `data`, as the Rust test computes it."""
    h = 0xCBF29CE484222325
    for b in data:
        h ^= b
        h = (h * 0x100000001B3) & 0xFFFFFFFFFFFFFFFF
    return f"{h:016x}"


def orbit(cam):
    """envmap's OrbitCamera (camera.rs): eye, forward and up."""
    yaw, pitch = math.radians(cam.get("yaw", 25.0)), math.radians(cam.get("pitch", 18.0))
    dist = cam.get("distance", 3.4)
    target = cam.get("target", [0.0, 0.0, 0.0])
    off = (math.cos(pitch) * math.sin(yaw), math.sin(pitch), math.cos(pitch) * math.cos(yaw))
    eye = [target[i] + dist * off[i] for i in range(3)]
    fwd = [-o for o in off]
    right = (math.cos(yaw), 0.0, -math.sin(yaw))
    up = (right[1] * fwd[2] - right[2] * fwd[1], right[2] * fwd[0] - right[0] * fwd[2], right[0] * fwd[1] - right[1] * fwd[0])
    n = math.sqrt(sum(u * u for u in up))
    return eye, fwd, [u / n for u in up], cam.get("fov", 50.0)


def transform(mi, obj, shape):
    """An object's placement (scene_file.rs): scale, then rotation (degrees about x, y, z,
    applied z, then x, then y), then translation; Mitsuba's rectangle lies in xy, facing +Z,
    where envmap's plane lies in xz, facing +Y."""
    s = obj.get("scale", 1.0)
    s = [s, s, s] if isinstance(s, (int, float)) else s
    rx, ry, rz = obj.get("rotation", [0.0, 0.0, 0.0])
    default = {"cube": 0.75, "plane": 4.0}.get(shape, 1.0)
    if "scale" not in obj:
        s = [default] * 3
    t = mi.ScalarTransform4f().translate(obj.get("position", [0.0, -1.0, 0.0] if shape == "plane" else [0.0, 0.0, 0.0]))
    if shape == "cube" and "rotation" not in obj:
        t = t.rotate([0, 1, 0], math.degrees(-0.35))
    t = t.rotate([0, 1, 0], ry).rotate([1, 0, 0], rx).rotate([0, 0, 1], rz).scale(s)
    if shape == "plane":
        t = t.rotate([1, 0, 0], -90.0)
    return t


def material(obj):
    """The Mitsuba BSDF (and interior medium) of an object's envmap material."""
    preset = obj.get("material")
    ior = obj.get("ior", PRESET_IORS.get(preset))
    rough = obj.get("roughness", 0.0)
    alpha = max(rough * rough, 1e-4)
    if ior is None:
        if obj.get("f0") not in ("metal", 1.0):
            sys.exit(f"only mirrors and clear objects have a reference: {obj}")
        if rough > 0.0:
            return {"type": "roughconductor", "material": "none", "distribution": "ggx", "alpha": alpha}, None
        return {"type": "conductor", "material": "none"}, None
    if not obj.get("exact_fresnel", False):
        sys.exit("clear objects are compared with the exact Fresnel equations (exact_fresnel = true)")
    if obj.get("thin", False):
        return {"type": "thindielectric", "int_ior": ior, "ext_ior": 1.0}, None
    bsdf = {"type": "dielectric", "int_ior": ior, "ext_ior": 1.0}
    if rough > 0.0:
        bsdf = {"type": "roughdielectric", "distribution": "ggx", "alpha": alpha, "int_ior": ior, "ext_ior": 1.0}
    medium = None
    att = obj.get("attenuation")
    if att:
        sigma = [-math.log(c) / att["distance"] for c in att["color"]]
        top = max(sigma)
        # An RGB value is a reflectance, at most 1: the extinction is scaled instead.
        medium = {
            "type": "homogeneous",
            "albedo": 0.0,
            "sigma_t": {"type": "rgb", "value": [s / top for s in sigma]},
            "scale": top,
        }
    return bsdf, medium


def scene_dict(mi, doc, pano, white=False):
    eye, fwd, up, fov = orbit(doc.get("camera", {}))
    target = [eye[i] + fwd[i] for i in range(3)]
    d = {
        "type": "scene",
        "sensor": {
            "type": "perspective",
            "fov": fov,
            "fov_axis": "smaller",
            "to_world": mi.ScalarTransform4f().look_at(origin=eye, target=target, up=up),
            "film": {"type": "hdrfilm", "width": WIDTH, "height": HEIGHT, "rfilter": {"type": "box"}, "pixel_format": "rgb"},
        },
    }
    if white:
        d["emitter"] = {"type": "constant", "radiance": {"type": "rgb", "value": 1.0}}
    else:
        d["emitter"] = {"type": "envmap", "filename": pano, "to_world": mi.ScalarTransform4f().rotate([0, 1, 0], 180.0)}
    media = False
    for i, obj in enumerate(doc.get("objects", [])):
        shape = obj["shape"]
        kind = {"sphere": "sphere", "cube": "cube", "plane": "rectangle"}[shape]
        bsdf, medium = material(obj)
        entry = {"type": kind, "to_world": transform(mi, obj, shape), "bsdf": bsdf}
        if medium:
            entry["interior"] = medium
            media = True
        d[f"object{i}"] = entry
    d["integrator"] = {"type": "volpath" if media else "path", "max_depth": 128, "rr_depth": 64}
    return d


def mask_of(mi, scene):
    """Pixels whose centre's primary ray meets an object."""
    import drjit as dr

    sensor = scene.sensors()[0]
    idx = dr.arange(mi.UInt32, WIDTH * HEIGHT)
    x, y = idx % WIDTH, idx // WIDTH
    pos = mi.Point2f((mi.Float(x) + 0.5) / WIDTH, (mi.Float(y) + 0.5) / HEIGHT)
    ray, _ = sensor.sample_ray(0.0, 0.5, pos, mi.Point2f(0.5, 0.5))
    si = scene.ray_intersect(ray)
    return [bool(v) for v in si.is_valid().numpy()]


def near_mask(mask):
    """The mask grown by two pixels, as an array of 0 and 1."""
    import numpy as np

    m = np.array(mask, dtype=bool).reshape(HEIGHT, WIDTH)
    grown = m.copy()
    for dy in range(-2, 3):
        for dx in range(-2, 3):
            grown |= np.roll(np.roll(m, dy, axis=0), dx, axis=1)
    return grown.astype(np.float32)


def codes(v):
    """Linear radiance to an sRGB code in [0, 255], unrounded."""
    v = min(max(v, 0.0), 1.0)
    s = v * 12.92 if v <= 0.0031308 else 1.055 * v ** (1 / 2.4) - 0.055
    return 255.0 * s


def render(mi, scene, spp, seed):
    import numpy as np

    return np.array(mi.render(scene, spp=spp, seed=seed))


def write_exr(mi, path, image):
    bmp = mi.Bitmap(image).convert(mi.Bitmap.PixelFormat.RGB, mi.Struct.Type.Float16, srgb_gamma=False)
    bmp.write(path)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("names", nargs="*", help="scenes to render (default: every one)")
    ap.add_argument("--envmap", default=os.path.join(ROOT, "target", "release", "envmap"), help="the envmap binary")
    ap.add_argument("--spp", type=int, default=0, help="samples a pixel (default: by material)")
    args = ap.parse_args()
    import mitsuba as mi

    if mi.__version__ != MITSUBA:
        sys.exit(f"this script is pinned to mitsuba=={MITSUBA} (found {mi.__version__})")
    mi.set_variant(VARIANT)
    names = args.names or sorted(f[:-5] for f in os.listdir(SCENES) if f.endswith(".toml"))
    work = os.path.join(ROOT, "target", "truth")
    os.makedirs(work, exist_ok=True)
    panos = {}
    for name in names:
        path = os.path.join(SCENES, name + ".toml")
        raw = open(path, "rb").read()
        doc = tomllib.loads(raw.decode())
        env = os.path.normpath(os.path.join(SCENES, doc["environment"]))
        if env not in panos:
            pano = os.path.join(work, os.path.basename(env) + "-panorama.exr")
            subprocess.run(
                [args.envmap, "convert", env, "--layout", "panorama", "--width", str(PANORAMA_WIDTH), "--out", pano, "--force"],
                check=True,
            )
            panos[env] = pano
        objects = doc.get("objects", [])
        clear = any("material" in o or "ior" in o for o in objects)
        rough = any(o.get("roughness", 0.0) > 0.0 for o in objects)
        spp = args.spp or (256 if not objects else 4096 if (clear or rough) else 1024)
        scene = mi.load_dict(scene_dict(mi, doc, panos[env]))
        # Two halves with their own seeds: their mean is the reference, their difference its noise.
        a, b = render(mi, scene, spp // 2, 1), render(mi, scene, spp // 2, 2)
        image = (a + b) / 2
        mask = mask_of(mi, scene) if objects else [True] * (WIDTH * HEIGHT)
        diffs = [
            abs(codes(a[i // WIDTH, i % WIDTH, c]) - codes(b[i // WIDTH, i % WIDTH, c]))
            for i in range(WIDTH * HEIGHT)
            if mask[i]
            for c in range(3)
        ]
        # The mean of two halves has half the variance of one: its noise in codes is about
        # half the halves' mean difference.
        noise = float(0.5 * sum(diffs) / max(len(diffs), 1))
        if objects:
            # Only the objects are compared (the skybox scenes hold the background): the
            # rest is stored black, which takes next to no room.
            image = image * near_mask(mask)[:, :, None]
        write_exr(mi, os.path.join(TRUTH, name + ".exr"), image)
        meta = {
            "scene": f"scenes/{name}.toml",
            "scene_fnv1a64": fnv1a64(raw),
            "size": [WIDTH, HEIGHT],
            "camera": doc.get("camera", {}),
            "samples_per_pixel": spp,
            "renderer": f"mitsuba {mi.__version__} ({VARIANT}), integrator {scene_dict(mi, doc, '')['integrator']['type']}, box pixel filter",
            "environment": f"envmap convert {doc['environment']} --layout panorama --width {PANORAMA_WIDTH}, Mitsuba envmap emitter turned 180 degrees about +Y",
            "noise_codes": round(noise, 3),
        }
        if rough and not clear:
            white = mi.load_dict(scene_dict(mi, doc, panos[env], white=True))
            albedo = render(mi, white, 1024, 3) * near_mask(mask)[:, :, None]
            write_exr(mi, os.path.join(TRUTH, name + "-albedo.exr"), albedo)
            meta["albedo"] = f"{name}-albedo.exr: the same view in a white world, {1024} samples a pixel"
        with open(os.path.join(TRUTH, name + ".json"), "w") as f:
            json.dump(meta, f, indent=2)
            f.write("\n")
        print(f"{name}: {spp} spp, noise {noise:.2f} codes", flush=True)


if __name__ == "__main__":
    main()
