"""One draw through fixed function: client-side vertex arrays (glVertexPointer, glNormalPointer,
glColorPointer, glTexCoordPointer per unit), the texture units of its stages or its environment
map, then glDrawArrays/glDrawElements (OpenGL 2.1 §2.8 Vertex Arrays)."""
from __future__ import annotations

import numpy as np
from OpenGL import GL

from . import textures

MODE = {"triangles": GL.GL_TRIANGLES, "strip": GL.GL_TRIANGLE_STRIP, "fan": GL.GL_TRIANGLE_FAN}
MODE_NAME = {"triangles": "GL_TRIANGLES", "strip": "GL_TRIANGLE_STRIP", "fan": "GL_TRIANGLE_FAN"}


def _f32(a) -> np.ndarray:
    return np.ascontiguousarray(np.asarray(a, dtype=np.float64).astype(np.float32))


def vertex_arrays(draw, keep: list) -> None:
    """Positions as given (3 or 4 components), normals, and the colour C = material colour ×
    vertex colour (the spec's C: GL has no product of the two without lighting, so it is formed
    here, in float64, and given GL as the vertex colour it lights or passes on)."""
    mesh = draw.mesh
    n = mesh.positions.shape[0]
    pos = keep_array(keep, _f32(mesh.positions))
    GL.glEnableClientState(GL.GL_VERTEX_ARRAY)
    GL.glVertexPointer(pos.shape[1], GL.GL_FLOAT, 0, pos)
    vertex = mesh.colors if mesh.colors is not None else np.ones((n, 4))
    color = keep_array(keep, _f32(np.asarray(vertex, dtype=np.float64) * np.asarray(draw.material.color)))
    GL.glEnableClientState(GL.GL_COLOR_ARRAY)
    GL.glColorPointer(4, GL.GL_FLOAT, 0, color)
    if mesh.normals is not None:
        normals = keep_array(keep, _f32(mesh.normals))
        GL.glEnableClientState(GL.GL_NORMAL_ARRAY)
        GL.glNormalPointer(GL.GL_FLOAT, 0, normals)
    else:
        GL.glDisableClientState(GL.GL_NORMAL_ARRAY)


def keep_array(keep: list, arr):
    keep.append(arr)        # client arrays must outlive the draw call that reads them
    return arr


def bind_stages(scene, draw, keep: list, names: list, env_map=textures.TEX_ENV) -> list:
    """Each stage on its own unit: texture, sampler, environment, coordinates; returns lines
    saying what each unit was given (for Frame.debug)."""
    lines = []
    for unit, stage in enumerate(draw.stages):
        tex = scene.texture(stage.sampler.texture)
        GL.glActiveTexture(GL.GL_TEXTURE0 + unit)
        GL.glClientActiveTexture(GL.GL_TEXTURE0 + unit)
        target, name = textures.upload(tex)
        names.append(name)
        textures.set_sampler(target, stage.sampler)
        GL.glEnable(target)
        textures.set_env(unit, stage.combine, env_map)
        textures.texture_matrix(stage.transform)
        _coordinates(stage, draw.mesh, keep)
        lines.append(f"unit {unit}: {tex.kind} {tex.name!r} {tex.format} {tuple(tex.size)} mipmaps "
                     f"{tex.mipmaps if isinstance(tex.mipmaps, str) else len(tex.mipmaps)}; "
                     f"{stage.sampler.min_filter}/{stage.sampler.mip_filter}/{stage.sampler.mag_filter} "
                     f"wrap {stage.sampler.wrap} aniso {stage.sampler.max_anisotropy}; env "
                     f"{'GL_COMBINE ' if unit and stage.combine in textures.COMBINE else ''}{stage.combine}; "
                     f"coords {stage.coords}")
    GL.glActiveTexture(GL.GL_TEXTURE0)
    GL.glClientActiveTexture(GL.GL_TEXTURE0)
    return lines


def _coordinates(stage, mesh, keep) -> None:
    if stage.coords in ("uv", "uvw"):
        coords = keep_array(keep, _f32(mesh.uvs if stage.coords == "uv" else mesh.uvw))
        GL.glEnableClientState(GL.GL_TEXTURE_COORD_ARRAY)
        GL.glTexCoordPointer(coords.shape[1], GL.GL_FLOAT, 0, coords)
    elif stage.coords == "object":
        textures.texgen(GL.GL_OBJECT_LINEAR, textures.IDENTITY_PLANES)
    else:
        GL.glMatrixMode(GL.GL_MODELVIEW)
        GL.glPushMatrix()
        GL.glLoadIdentity()                  # eye planes are taken through the inverse model-view
        textures.texgen(GL.GL_EYE_LINEAR, textures.EYE_PLANES)
        GL.glPopMatrix()


def bind_envmap(scene, env, names: list) -> list:
    """Unit 0: the map at level 0, bilinear, clamped to the edge, GL_MODULATE with the unlit C;
    coordinates from GL_SPHERE_MAP (s, t) or GL_REFLECTION_MAP (s, t, r), per vertex."""
    tex = scene.texture(env.texture)
    GL.glActiveTexture(GL.GL_TEXTURE0)
    target, name = textures.upload(tex)
    names.append(name)
    GL.glTexParameteri(target, GL.GL_TEXTURE_MIN_FILTER, GL.GL_LINEAR)
    GL.glTexParameteri(target, GL.GL_TEXTURE_MAG_FILTER, GL.GL_LINEAR)
    for pname in (GL.GL_TEXTURE_WRAP_S, GL.GL_TEXTURE_WRAP_T, GL.GL_TEXTURE_WRAP_R):
        GL.glTexParameteri(target, pname, GL.GL_CLAMP_TO_EDGE)
    GL.glDisable(GL.GL_TEXTURE_CUBE_MAP_SEAMLESS)   # the spec clamps within the face
    GL.glEnable(target)
    GL.glTexEnvi(GL.GL_TEXTURE_ENV, GL.GL_TEXTURE_ENV_MODE, GL.GL_MODULATE)
    if env.mapping == "sphere":
        textures.texgen(GL.GL_SPHERE_MAP, axes=2)
    else:
        textures.texgen(GL.GL_REFLECTION_MAP, axes=3)
    GL.glEnable(GL.GL_NORMALIZE)
    return [f"unit 0: environment map {env.mapping} {tex.name!r} {tex.format}; texgen "
            f"{'GL_SPHERE_MAP (s, t)' if env.mapping == 'sphere' else 'GL_REFLECTION_MAP (s, t, r)'}; GL_MODULATE"]


def submit(mesh, keep: list) -> str:
    """The draw call; returns its text."""
    count = mesh.vertex_count
    if mesh.indices is not None:
        idx = keep_array(keep, np.ascontiguousarray(mesh.indices, dtype=np.uint32))
        GL.glDrawElements(MODE[mesh.topology], count, GL.GL_UNSIGNED_INT, idx)
        return f"glDrawElements({MODE_NAME[mesh.topology]}, {count}, GL_UNSIGNED_INT)"
    GL.glDrawArrays(MODE[mesh.topology], 0, count)
    return f"glDrawArrays({MODE_NAME[mesh.topology]}, 0, {count})"
