"""Generated GLSL 3.30 for the fixed-function state of one draw (docs/spec.md).

What a core-profile engine does: one small program per combination of fixed-function state,
generated from text and cached by its source. The state that shapes the source is the
`ProgramKey`: shading mode, the light types of the pass (in order), the depth mode, whether y is
flipped (flip_y below) and whether z must be remapped because the driver lacks glClipControl.
Everything numeric (matrices, material, light colours and vectors, w range) is a uniform.

Conventions (the spec's, written so GLSL computes them literally):

* Row vectors. A matrix `A` of the scene is uploaded column-major, so the GLSL `mat4` *is* `A`
  and the row-vector product `p · A` is written `p * A` (GLSL treats a vector on the left as a
  row vector). `u_modelview = W · view` and `u_normal_matrix = ((W · view)_3x3^-1)^T` are composed
  on the CPU in float64 (backend.py) and rounded to float32 once.
* Lighting in view space; `u_light_vec[i]` is `L = -normalize(direction_view)` for a directional
  light and the view-space position for a point light (moved to view space on the CPU).
* `flat` uses the `flat` qualifier: GL takes the value of the provoking vertex, which is the last
  vertex of each triangle under GL's default GL_LAST_VERTEX_CONVENTION (set explicitly).
* `gouraud` lights every vertex and lets the (perspective-correct) interpolator blend the clamped
  colours; `phong` interpolates the view-space normal as transformed (not normalised per vertex),
  the view-space position and C, renormalises N per fragment and lights there.
* `0^0 = 1` and "no highlight when N·L <= 0" are explicit, because GLSL's pow(0, y) is undefined
  for y <= 0 and pow(x, y) for x < 0.
* Depth mode `w`: gl_FragDepth = clamp((w - w_near) / (w_far - w_near), 0, 1) with
  w = 1 / gl_FragCoord.w, the perspective-correct w (gl_FragCoord.w is 1/w_clip interpolated
  linearly in window space).
* flip_y: clip y is negated, so GL's lower-left window transform computes the spec's
  y_win = (1 - y_ndc)/2 * H literally and memory row 0 is the image's top row; the mirror image
  reverses every triangle's winding, so the backend sets glFrontFace(GL_CW) with it. Negation is
  exact, and the driver's fill-rule tie-break then acts in the spec's y-down frame (see
  docs/backends.md for what llvmpipe and softpipe do with each choice).
* Without glClipControl (remap_z): gl_Position.z = 2 z - w turns the spec's clip volume
  0 <= z <= w into GL's -w <= z' <= w exactly, and GL's window depth (z'/w + 1)/2 equals z/w
  up to float32 rounding of the remap (see docs/backends.md).
"""
from __future__ import annotations

from dataclasses import dataclass

from . import glsl_fragment, texture_glsl

MAX_LIGHTS = 8
ATTRIBUTES = ("in_position", "in_normal", "in_color")
# Planted bugs (backends/moderngl_backend/planted.py), each one change of the generated source;
# they exist to prove that the suite detects them on a real driver.
PLANTED = ("truncate-color", "modelview-normals", "perspective-depth", "ungated-specular",
           "specular-times-material", "fog-inverted") + texture_glsl.PLANTED


@dataclass(frozen=True)
class ProgramKey:
    shading: str            # unlit | flat | gouraud | phong
    lights: tuple = ()      # light types in pass order: 'directional' | 'point'
    depth_mode: str = "z"   # z | w
    remap_z: bool = False   # True when glClipControl is missing
    flip_y: bool = True     # negate clip y: window y then points down, like the spec's
    planted: tuple = ()     # names from PLANTED; empty for the real backend
    fog: str = "none"       # none | linear | exp | exp2 (glsl_fragment.py)
    alpha_func: str = "always"   # the alpha test's compare function; always = off
    stages: tuple = ()      # texture_glsl.StageKey per texture stage of the draw

    @property
    def lit(self) -> bool:
        return self.shading != "unlit"


_HEADER = "#version 330 core\n"

_LIGHTING = """
uniform float u_ka;
uniform float u_kd;
uniform float u_ks;
uniform float u_shininess;
{light_uniforms}
// The lecture's Phong model in view space (docs/spec.md, Lighting and shading).
vec3 shade(vec3 P, vec3 N, vec3 C) {{
    vec3 V = -normalize(P);
    vec3 rgb = C * u_ka;
{light_terms}
    return clamp(rgb, 0.0, 1.0);
}}
"""

_LIGHT_TERM = """    {{
        vec3 L = {L};
        float nl = dot(N, L);
        vec3 R = 2.0 * nl * N - L;
        float s = 0.0;
        if ({gate}) {{   // no highlight from a light behind the surface (spec, as GL)
            float rv = max(0.0, dot(R, V));
            s = (u_shininess == 0.0) ? 1.0 : ((rv > 0.0) ? pow(rv, u_shininess) : 0.0);
        }}
        rgb += C * u_light_color[{i}] * (u_kd * max(0.0, nl)) + {specular_colour}u_light_color[{i}] * (u_ks * s);
    }}
"""


def _lighting(key: ProgramKey) -> str:
    n = len(key.lights)
    if n:
        uniforms = (f"uniform vec3 u_light_color[{n}];\n"
                    f"uniform vec3 u_light_vec[{n}];   // directional: L; point: view-space position\n")
    else:
        uniforms = ""
    terms = []
    gate = "true" if "ungated-specular" in key.planted else "nl > 0.0"
    specular_colour = "C * " if "specular-times-material" in key.planted else ""
    for i, kind in enumerate(key.lights):
        L = f"u_light_vec[{i}]" if kind == "directional" else f"normalize(u_light_vec[{i}] - P)"
        terms.append(_LIGHT_TERM.format(L=L, i=i, gate=gate, specular_colour=specular_colour))
    return _LIGHTING.format(light_uniforms=uniforms, light_terms="".join(terms))


def vertex_shader(key: ProgramKey) -> str:
    src = [_HEADER, """
uniform mat4 u_modelview;     // W . view, row-vector convention: p_view = p * u_modelview
uniform mat4 u_projection;    // p_clip = p_view * u_projection
uniform vec4 u_material_color;
in vec4 in_position;
in vec4 in_color;
"""]
    if key.lit:
        src.append("uniform mat3 u_normal_matrix;  // ((W . view)_3x3^-1)^T, n_view = n * u_normal_matrix\n"
                   "in vec3 in_normal;\n")
    if key.shading in ("flat", "gouraud"):
        src.append(_lighting(key))
        qual = "flat " if key.shading == "flat" else ""
        src.append(f"{qual}out vec4 v_rgba;\n")
    elif key.shading == "phong":
        src.append("out vec3 v_position_view;\nout vec3 v_normal_view;\nout vec4 v_color;\n")
    else:
        src.append("out vec4 v_color;\n")
    if _perspective_depth(key):
        src.append("out float v_depth;\n")
    src.append(glsl_fragment.vertex_declarations(key.fog))
    src.append(texture_glsl.vertex_declarations(key.stages, key.planted))
    body = ["    vec4 p_view = in_position * u_modelview;\n",
            "    gl_Position = p_view * u_projection;\n", glsl_fragment.vertex_body(key.fog),
            texture_glsl.vertex_body(key.stages)]
    if _perspective_depth(key):
        body.append("    v_depth = gl_Position.z / gl_Position.w;   // planted: z/w as a smooth varying\n")
    if key.flip_y:
        body.append("    gl_Position.y = -gl_Position.y;   // y_win = (1 - y_ndc)/2 H: row 0 is the top\n")
    if key.remap_z:
        body.append("    gl_Position.z = 2.0 * gl_Position.z - gl_Position.w;  // [0,w] -> [-w,w]\n")
    body.append("    vec4 C = u_material_color * in_color;\n")
    if key.lit:
        normal_matrix = "mat3(u_modelview)" if "modelview-normals" in key.planted else "u_normal_matrix"
        body.append("    vec3 P = p_view.xyz / p_view.w;\n"
                    f"    vec3 n_view = in_normal * {normal_matrix};\n")
    if key.shading in ("flat", "gouraud"):
        body.append("    v_rgba = vec4(shade(P, normalize(n_view), C.rgb), C.a);\n")
    elif key.shading == "phong":
        body.append("    v_position_view = P;\n    v_normal_view = normalize(n_view);\n    v_color = C;\n")
    else:
        body.append("    v_color = C;\n")
    src.append("void main() {\n" + "".join(body) + "}\n")
    return "".join(src)


def fragment_shader(key: ProgramKey) -> str:
    src = [_HEADER]
    if key.depth_mode == "w":
        src.append("uniform float u_w_near;\nuniform float u_w_far;\n")
    if key.shading in ("flat", "gouraud"):
        qual = "flat " if key.shading == "flat" else ""
        src.append(f"{qual}in vec4 v_rgba;\n")
        colour = "v_rgba"
    elif key.shading == "phong":
        src.append("in vec3 v_position_view;\nin vec3 v_normal_view;\nin vec4 v_color;\n")
        src.append(_lighting(key))
        colour = "vec4(shade(v_position_view, normalize(v_normal_view), v_color.rgb), v_color.a)"
    else:
        src.append("in vec4 v_color;\n")
        colour = "v_color"
    if _perspective_depth(key):
        src.append("in float v_depth;\n")
    src.append(glsl_fragment.fragment_declarations(key.fog, key.alpha_func))
    src.append(texture_glsl.fragment_declarations(key.stages, key.planted))
    src.append("out vec4 f_color;\nvoid main() {\n")
    src.append(texture_glsl.fragment_apply(key.stages, colour, key.planted) if key.stages
               else f"    f_color = clamp({colour}, 0.0, 1.0);\n")
    src.append(glsl_fragment.fragment_body(key.fog, key.alpha_func, key.planted))
    if "truncate-color" in key.planted:
        src.append("    f_color = floor(f_color * 255.0) / 255.0;   // planted: truncation, not rounding\n")
    if _perspective_depth(key):
        src.append("    gl_FragDepth = v_depth;\n")
    if key.depth_mode == "w":
        src.append("    float w = 1.0 / gl_FragCoord.w;   // perspective-correct w\n"
                   "    gl_FragDepth = clamp((w - u_w_near) / (u_w_far - u_w_near), 0.0, 1.0);\n")
    src.append("}\n")
    return "".join(src)


def _perspective_depth(key: ProgramKey) -> bool:
    return "perspective-depth" in key.planted and key.depth_mode == "z"


def sources(key: ProgramKey) -> tuple:
    """(vertex shader, fragment shader) for one fixed-function state."""
    if key.shading not in ("unlit", "flat", "gouraud", "phong"):
        raise ValueError(f"unknown shading {key.shading!r}")
    unknown = set(key.planted) - set(PLANTED)
    if unknown:
        raise ValueError(f"unknown planted bug(s) {sorted(unknown)}")
    if len(key.lights) > MAX_LIGHTS:
        raise ValueError(f"{len(key.lights)} lights exceeds {MAX_LIGHTS}")
    return vertex_shader(key), fragment_shader(key)
