"""The vertex stage as fixed function states it: the matrix stack and glLight/glMaterial/
glLightModel (OpenGL 2.1 §2.11 Coordinate Transformations, §2.14.1 Lighting).

Eye space. The spec's view space has the viewer looking along +z; GL's eye space along -z, and
GL_SPHERE_MAP and GL_REFLECTION_MAP are written for that. So the model-view matrix is
`W · view · Z` with Z = diag(1, 1, -1) (glScaled(1, 1, -1) first on the stack), and the
projection `Z · projection` (Z · Z = I, a negation: exact). Lighting, fog's |z| and every
distance are unchanged by the mirror.

The lecture's model in GL terms (docs/backends.md, "glfixed"): C = material colour × vertex
colour is the vertex colour, tracked as ambient and diffuse material (GL_COLOR_MATERIAL); the
scene ambient GL_LIGHT_MODEL_AMBIENT is (k_a, k_a, k_a), so e + a_cm·a_cs = C·k_a; each light's
ambient is 0, its diffuse C_L·k_d, its specular C_L with material specular k_s;
GL_LIGHT_MODEL_LOCAL_VIEWER true (V = -normalize(P), as the spec), one-sided, single colour
(texturing acts on the whole lit colour), no attenuation, no spot. GL_NORMALIZE renormalises
the normal after the inverse-transpose model-view (the spec's N).
"""
from __future__ import annotations

import numpy as np
from OpenGL import GL

MAX_SHININESS = 128.0       # GL_SHININESS range (OpenGL 2.1 Table 2.11)


def _rows(m) -> np.ndarray:
    """A row-vector matrix as glLoadMatrixd/glMultMatrixd take it: its rows in order, which GL
    reads column-major, so GL's column-vector matrix is its transpose (the same transform)."""
    return np.ascontiguousarray(np.asarray(m, dtype=np.float64))


def load_projection(projection, remap_z: bool) -> None:
    """GL_PROJECTION = (Z · projection · F_y [· R_z]) in row-vector terms: F_y negates clip y so
    GL's lower-left window transform gives the spec's row 0 at the top (front faces are then
    clockwise: glFrontFace(GL_CW)); R_z (z' = 2z - w) only without glClipControl."""
    GL.glMatrixMode(GL.GL_PROJECTION)
    GL.glLoadIdentity()
    if remap_z:
        GL.glMultMatrixd(_rows([[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 2, 0], [0, 0, -1, 1]]))
    GL.glScaled(1.0, -1.0, 1.0)
    GL.glMultMatrixd(_rows(projection))
    GL.glScaled(1.0, 1.0, -1.0)


def load_view(view) -> None:
    """GL_MODELVIEW = view · Z (row-vector terms): the pass's eye space, before any draw's matrices."""
    GL.glMatrixMode(GL.GL_MODELVIEW)
    GL.glLoadIdentity()
    GL.glScaled(1.0, 1.0, -1.0)
    GL.glMultMatrixd(_rows(view))


def push_draw_matrices(scene, draw) -> None:
    """glPushMatrix, then the scene graph root to leaf, then the draw's model (W · view · Z)."""
    GL.glMatrixMode(GL.GL_MODELVIEW)
    GL.glPushMatrix()
    for name in draw.node:                       # root first: GL post-multiplies
        GL.glMultMatrixd(_rows(scene.node(name).matrix))
    GL.glMultMatrixd(_rows(draw.model))


def pop_draw_matrices() -> None:
    GL.glMatrixMode(GL.GL_MODELVIEW)
    GL.glPopMatrix()


def place_lights(lights, directional_w: float = 0.0, point_w: float = 1.0) -> None:
    """glLight(GL_POSITION) with the pass's view on the model-view stack: GL moves each position
    to eye space itself. Directional: (-direction, 0), the direction *towards* the light; point:
    (position, 1). The w's are parameters only so a planted bug can swap them."""
    for i in range(GL.glGetIntegerv(GL.GL_MAX_LIGHTS)):
        GL.glDisable(GL.GL_LIGHT0 + i)
    for i, light in enumerate(lights):
        n = GL.GL_LIGHT0 + i
        if light.type == "directional":
            pos = (*(-float(c) for c in light.direction), directional_w)
        else:
            pos = (*(float(c) for c in light.position), point_w)
        GL.glLightfv(n, GL.GL_POSITION, pos)
        GL.glLightfv(n, GL.GL_AMBIENT, (0.0, 0.0, 0.0, 1.0))
        GL.glLightf(n, GL.GL_CONSTANT_ATTENUATION, 1.0)
        GL.glLightf(n, GL.GL_LINEAR_ATTENUATION, 0.0)
        GL.glLightf(n, GL.GL_QUADRATIC_ATTENUATION, 0.0)
        GL.glLightf(n, GL.GL_SPOT_CUTOFF, 180.0)


def light_model() -> None:
    """The lecture's choices where GL offers one (set once per scene)."""
    GL.glLightModeli(GL.GL_LIGHT_MODEL_LOCAL_VIEWER, GL.GL_TRUE)
    GL.glLightModeli(GL.GL_LIGHT_MODEL_TWO_SIDE, GL.GL_FALSE)
    GL.glLightModeli(GL.GL_LIGHT_MODEL_COLOR_CONTROL, GL.GL_SINGLE_COLOR)
    GL.glColorMaterial(GL.GL_FRONT_AND_BACK, GL.GL_AMBIENT_AND_DIFFUSE)


def light_draw(draw, lights) -> None:
    """GL_LIGHTING for a lit draw (per vertex; flat or smooth by glShadeModel), off for unlit."""
    if draw.shading == "unlit" or draw.envmap is not None:
        GL.glDisable(GL.GL_LIGHTING)
        GL.glDisable(GL.GL_COLOR_MATERIAL)
        GL.glShadeModel(GL.GL_SMOOTH)
        return
    m = draw.material
    GL.glShadeModel(GL.GL_FLAT if draw.shading == "flat" else GL.GL_SMOOTH)
    GL.glEnable(GL.GL_LIGHTING)
    GL.glEnable(GL.GL_COLOR_MATERIAL)
    GL.glLightModelfv(GL.GL_LIGHT_MODEL_AMBIENT, (m.ka, m.ka, m.ka, 1.0))
    GL.glMaterialfv(GL.GL_FRONT_AND_BACK, GL.GL_EMISSION, (0.0, 0.0, 0.0, 1.0))
    GL.glMaterialfv(GL.GL_FRONT_AND_BACK, GL.GL_SPECULAR, (m.ks, m.ks, m.ks, 1.0))
    GL.glMaterialf(GL.GL_FRONT_AND_BACK, GL.GL_SHININESS, min(float(m.shininess), MAX_SHININESS))
    for i, light in enumerate(lights):
        c = [float(v) for v in light.color]
        GL.glLightfv(GL.GL_LIGHT0 + i, GL.GL_DIFFUSE, (*(v * m.kd for v in c), 1.0))
        GL.glLightfv(GL.GL_LIGHT0 + i, GL.GL_SPECULAR, (*c, 1.0))
        GL.glEnable(GL.GL_LIGHT0 + i)
