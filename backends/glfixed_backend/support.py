"""What fixed function cannot stand for, said before anything is drawn (backends.base.Unsupported).

Each reason names the spec's model and the fixed-function one, so a report says why a scene
was not compared rather than failing a different model (docs/backends.md, "glfixed")."""
from __future__ import annotations

from backends.base import Unsupported

BLINN = ("specular k_s > 0: fixed-function lighting's specular term is (N·H)^h with the half vector "
         "H = normalize(L + V) (Blinn–Phong, OpenGL 2.1 §2.14.1, Lighting), the spec's is (R·V)^h with the "
         "reflection vector (Phong): a different model, compared only where k_s = 0 or h = 0")
PER_PIXEL = ("phong shading: fixed-function lighting is evaluated per vertex (OpenGL 2.1 §2.14.1) and "
             "interpolated; the spec's per-pixel lighting of the renormalised interpolated normal needs a "
             "fragment shader")


def check_scene(scene, formats: dict) -> None:
    t = scene.target
    if t.accum_buffer or any(p.accum for p in scene.passes):
        raise Unsupported("accumulation buffer: an EGL surfaceless context has no accumulation bits and a "
                          "framebuffer object has no accumulation attachment, so glAccum has nothing to use")
    if t.depth_mode == "w":
        raise Unsupported("depth_mode w: fixed function stores window z (z_ndc interpolated linearly in the "
                          "window); a depth from the perspective-correct w needs gl_FragDepth (a fragment shader)")
    if not formats.get((t.depth_format, t.stencil_bits), False):
        raise Unsupported(f"depth {t.depth_format} with {t.stencil_bits} stencil bits: the driver does not "
                          f"complete that framebuffer")
    for i, p in enumerate(scene.passes):
        for j, d in enumerate(p.draws):
            check_draw(scene, p, d, f"passes[{i}].draws[{j}]")


def check_draw(scene, p, d, where: str) -> None:
    if d.program is not None:
        raise Unsupported(f"{where}.program: the lecture's shader program is a program; fixed function has none")
    if d.bump is not None:
        raise Unsupported(f"{where}.bump: bump mapping perturbs the normal per pixel; fixed function lights "
                          f"per vertex and has no perturbed normal")
    if d.envmap is not None:
        if d.envmap.bump_texture is not None:
            raise Unsupported(f"{where}.envmap.bump_texture: environment-map bump mapping (EMBM) offsets the "
                              f"sphere-map coordinates per pixel by a texel; GL's texture environment has no "
                              f"dependent read (ATI_envmap_bumpmap is not in Mesa's software drivers)")
    elif d.shading == "phong":
        raise Unsupported(f"{where}: {PER_PIXEL}")
    lit = d.shading in ("flat", "gouraud") and d.envmap is None
    if lit and p.lights and d.material.ks > 0 and d.material.shininess != 0:
        raise Unsupported(f"{where}: {BLINN}")
    if d.stages and scene.target.supersample != 1:
        raise Unsupported("target.supersample: textured scenes are single-sample (docs/spec.md, Texturing)")
    for k, stage in enumerate(d.stages):
        check_stage(scene, stage, f"{where}.stages[{k}]")


def check_stage(scene, stage, where: str) -> None:
    tex = scene.texture(stage.sampler.texture)
    if tex.procedural:
        raise Unsupported(f"{where}: a procedural ({tex.pattern}) texture is evaluated per pixel from its "
                          f"coordinates; fixed function only samples stored texels")
    if stage.sampler.footprint == "ripmap":
        raise Unsupported(f"{where}: ripmaps (levels reduced per axis) are no GL texture type; the level "
                          f"choice per axis needs a shader")
    if stage.sampler.footprint == "sat":
        raise Unsupported(f"{where}: summed-area tables are no GL filter; the four-corner read needs a shader")
