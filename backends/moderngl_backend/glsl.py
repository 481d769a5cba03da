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
* One fragment order for every family (docs/spec.md, "The fragment pipeline"), written once in
  `fragment_main`: the shaded colour (unlit, flat, Gouraud, Phong, a bump-mapped normal, an
  environment lookup or the lecture's program, glsl_seed.py) → the texture stages, each combine
  clamped → the alpha test (a discard, which precedes GL's stencil and depth tests) → fog on RGB
  → f_color, which GL blends and writes.
* Without glClipControl (remap_z): gl_Position.z = 2 z - w turns the spec's clip volume
  0 <= z <= w into GL's -w <= z' <= w exactly, and GL's window depth (z'/w + 1)/2 equals z/w
  up to float32 rounding of the remap (see docs/backends.md).
"""
from __future__ import annotations

from dataclasses import dataclass

from . import glsl_fragment, glsl_seed, texture_glsl

MAX_LIGHTS = 8
# Planted bugs (backends/moderngl_backend/planted.py), each one change of the generated source;
# they exist to prove that the suite detects them on a real driver.
PLANTED = ("truncate-color", "modelview-normals", "perspective-depth", "ungated-specular",
           "specular-times-material", "bump-dv-sign", "seed-exponent-16", "fog-inverted",
           "fog-before-texture", "alpha-before-texture") + texture_glsl.PLANTED
# the plants that show only where two stages of the pipeline meet (a texture stage and fog or
# the alpha test after it): they change textured programs only
CROSS_STAGE_PLANTED = ("fog-before-texture", "alpha-before-texture", "stage-clamp-late")


@dataclass(frozen=True)
class ProgramKey:
    shading: str            # unlit | flat | gouraud | phong
    lights: tuple = ()      # light types in pass order: 'directional' | 'point'
    depth_mode: str = "z"   # z | w
    remap_z: bool = False   # True when glClipControl is missing
    flip_y: bool = True     # negate clip y: window y then points down, like the spec's
    planted: tuple = ()     # names from PLANTED; empty for the real backend
    bump: bool = False      # phong with a bump-mapped normal (docs/spec.md, Bump mapping)
    envmap: str = ""        # '' | 'sphere' | 'cube' | 'sphere-bump' (docs/spec.md, Environment mapping)
    program: str = ""       # '' | 'seed': the lecture's shader program instead of the fixed function
    fog: str = "none"       # none | linear | exp | exp2 (glsl_fragment.py)
    alpha_func: str = "always"   # the alpha test's compare function; always = off
    stages: tuple = ()      # texture_glsl.StageKey per texture stage of the draw

    @property
    def lit(self) -> bool:
        return self.shading != "unlit"

    @property
    def uses_uv(self) -> bool:
        """The mesh's (u, v) is a vertex attribute: for a stage, a bump map, an environment
        map's bump texture (read at v_uv) or the program."""
        return bool(self.stages or self.bump or self.envmap or self.program)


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


_BUMP = """
uniform int u_height_kind;      // 0 sines, 1 ridges
uniform int u_surface_kind;     // 0 plane, 1 sphere, 2 torus
uniform float u_amplitude;
uniform vec2 u_frequency;
uniform vec2 u_size;
uniform mat3 u_normal_matrix;
const float TWO_PI = 6.283185307179586;
const float PI = 3.141592653589793;
const float FD_STEP = 1.0 / 256.0;   // central differences, as hardware differences texels

uniform sampler2D u_height;      // kind 2: a height texture, bilinear, clamped to the edge

float height(vec2 q) {{
    if (u_height_kind == 0)
        return u_amplitude * sin(TWO_PI * u_frequency.x * q.x) * sin(TWO_PI * u_frequency.y * q.y);
    if (u_height_kind == 1)
        return u_amplitude * sin(TWO_PI * dot(u_frequency, q));
    return u_amplitude * texture(u_height, q).r;
}}

// The surface tangents S_u, S_v in closed form.
void tangents(vec2 q, out vec3 su, out vec3 sv) {{
    float a = u_size.x, b = u_size.y;
    if (u_surface_kind == 0) {{
        su = vec3(2.0 * a, 0.0, 0.0);
        sv = vec3(0.0, 2.0 * b, 0.0);
        return;
    }}
    float ca = cos(TWO_PI * q.x), sa = sin(TWO_PI * q.x);
    if (u_surface_kind == 1) {{
        float cp = cos(PI * q.y), sp = sin(PI * q.y);
        su = TWO_PI * a * vec3(-sa * sp, ca * sp, 0.0);
        sv = PI * a * vec3(ca * cp, sa * cp, sp);
        return;
    }}
    float cb = cos(TWO_PI * q.y), sb = sin(TWO_PI * q.y);
    su = TWO_PI * (a + b * cb) * vec3(-sa, ca, 0.0);
    sv = TWO_PI * b * vec3(-sb * ca, -sb * sa, cb);
}}

// Blinn's perturbed normal N + (b_u (N x S_v) - b_v (N x S_u)) / |N|, N = S_u x S_v, to view space.
vec3 bumped_normal(vec2 q) {{
    // a height texture is differenced one texel apart
    vec2 h = u_height_kind == 2 ? 1.0 / vec2(textureSize(u_height, 0)) : vec2(FD_STEP);
    vec2 du = vec2(h.x, 0.0), dv = vec2(0.0, h.y);
    float bu = (height(q + du) - height(q - du)) / (2.0 * h.x);
    float bv = {bv_sign}(height(q + dv) - height(q - dv)) / (2.0 * h.y);
    vec3 su, sv;
    tangents(q, su, sv);
    vec3 n = cross(su, sv);
    vec3 p = n + (bu * cross(n, sv) - bv * cross(n, su)) / length(n);
    return p * u_normal_matrix;
}}
"""


_ENVMAP = """
uniform {sampler} u_env;
{bump_uniforms}
// C * env(R): R = E - 2 (N.E) N in view space, z flipped into GL's eye space (which looks along -z).
vec4 env_colour(vec3 P, vec3 N) {{
    vec3 e = normalize(P);
    vec3 r = e - 2.0 * dot(N, e) * N;
    r.z = -r.z;
{lookup}
}}
"""
_SPHERE_LOOKUP = """    float m = 2.0 * sqrt(r.x * r.x + r.y * r.y + (r.z + 1.0) * (r.z + 1.0));
    vec2 st = r.xy / m + 0.5;   // OpenGL's sphere map
{bump}    return texture(u_env, st);"""
_EMBM = """    vec2 d = 2.0 * texture(u_env_bump, v_uv).rg - 1.0;   // (du, dv)
    st += vec2(dot(u_bump_row0, d), dot(u_bump_row1, d));
"""


def _envmap(key: ProgramKey) -> str:
    if key.envmap == "cube":
        # the driver selects the face and (s, t) by the GL table (section 8.13)
        return _ENVMAP.format(sampler="samplerCube", bump_uniforms="", lookup="    return texture(u_env, r);")
    bump = key.envmap == "sphere-bump"
    uniforms = "uniform sampler2D u_env_bump;\nuniform vec2 u_bump_row0;\nuniform vec2 u_bump_row1;\n" if bump else ""
    return _ENVMAP.format(sampler="sampler2D", bump_uniforms=uniforms,
                          lookup=_SPHERE_LOOKUP.format(bump=_EMBM if bump else ""))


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


_VERTEX_COMMON = """
uniform mat4 u_modelview;     // W . view, row-vector convention: p_view = p * u_modelview
uniform mat4 u_projection;    // p_clip = p_view * u_projection
uniform vec4 u_material_color;
"""


def attributes(key: ProgramKey) -> tuple:
    """(name, float count) of each vertex attribute, in the vertex buffer's interleaved order."""
    out = [("in_position", 4), ("in_normal", 3), ("in_color", 4)]
    if key.uses_uv:
        out.append(("in_uv", 2))
    if key.stages:
        out.append(("in_uvw", 3))
    return tuple(out)


def _attribute_declarations(key: ProgramKey) -> str:
    out = "in vec4 in_position;\nin vec4 in_color;\n"
    if key.lit:
        out += "in vec3 in_normal;\n"
    if key.uses_uv:
        out += "in vec2 in_uv;\n"
    if key.stages:
        out += "in vec3 in_uvw;\n"
    return out


def _vertex_shading(key: ProgramKey) -> tuple:
    """(declarations, statements) of the vertex shader's shading: step 1's per-vertex part."""
    if key.program == "seed":
        return glsl_seed.VERTEX_DECLARATIONS, glsl_seed.vertex_body(key.planted)
    decls, body = "", "    vec4 C = u_material_color * in_color;\n"
    if key.lit:
        decls += "uniform mat3 u_normal_matrix;  // ((W . view)_3x3^-1)^T, n_view = n * u_normal_matrix\n"
        normal_matrix = "mat3(u_modelview)" if "modelview-normals" in key.planted else "u_normal_matrix"
        body += ("    vec3 P = p_view.xyz / p_view.w;\n"
                 f"    vec3 n_view = in_normal * {normal_matrix};\n")
    if key.shading in ("flat", "gouraud"):
        qual = "flat " if key.shading == "flat" else ""
        decls += _lighting(key) + f"{qual}out vec4 v_rgba;\n"
        body += "    v_rgba = vec4(shade(P, normalize(n_view), C.rgb), C.a);\n"
    elif key.shading == "phong":
        decls += "out vec3 v_position_view;\nout vec3 v_normal_view;\nout vec4 v_color;\n"
        body += "    v_position_view = P;\n    v_normal_view = normalize(n_view);\n    v_color = C;\n"
        if key.bump or key.envmap:
            decls += "out vec2 v_uv;\n"
            body += "    v_uv = in_uv;\n"
    else:
        decls += "out vec4 v_color;\n"
        body += "    v_color = C;\n"
    return decls, body


def vertex_shader(key: ProgramKey) -> str:
    decls, shading = _vertex_shading(key)
    src = [_HEADER, _VERTEX_COMMON, _attribute_declarations(key), decls]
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
    body.append(shading)
    src.append("void main() {\n" + "".join(body) + "}\n")
    return "".join(src)


def _fragment_shading(key: ProgramKey) -> tuple:
    """(declarations, expression) of the shaded colour: step 1 of the fragment order."""
    if key.program == "seed":
        return glsl_seed.FRAGMENT_DECLARATIONS, glsl_seed.COLOUR
    if key.shading in ("flat", "gouraud"):
        qual = "flat " if key.shading == "flat" else ""
        return f"{qual}in vec4 v_rgba;\n", "v_rgba"
    if key.shading != "phong":
        return "in vec4 v_color;\n", "v_color"
    decls = "in vec3 v_position_view;\nin vec3 v_normal_view;\nin vec4 v_color;\n" + _lighting(key)
    normal = "v_normal_view"
    if key.bump:
        decls += "in vec2 v_uv;\n" + _BUMP.format(bv_sign="-" if "bump-dv-sign" in key.planted else "")
        normal = "bumped_normal(v_uv)"
    colour = f"vec4(shade(v_position_view, normalize({normal}), v_color.rgb), v_color.a)"
    if key.envmap:
        decls += "in vec2 v_uv;\n" + _envmap(key)
        colour = "v_color * env_colour(v_position_view, normalize(v_normal_view))"
    return decls, colour


def fragment_main(key: ProgramKey, colour: str) -> str:
    """main()'s statements in the spec's one fragment order (docs/spec.md): shading, texture
    stages, alpha test, [stencil test, depth test, stencil op and depth write: GL's, after the
    shader], fog, [blend and colour write: GL's]. `c` is the colour so far."""
    planted = key.planted if key.stages else ()   # the cross-stage plants need a texture stage
    shading = (f"    vec4 shaded = clamp({colour}, 0.0, 1.0);   // shading\n"
               "    vec4 c = shaded;\n")
    stages = texture_glsl.fragment_apply(key.stages, key.planted)
    alpha = glsl_fragment.alpha_test(key.alpha_func, "shaded" if "alpha-before-texture" in planted else "c")
    tests = "    // the stencil test, depth test, stencil op and depth write follow the shader (GL's)\n"
    fog = glsl_fragment.fog(key.fog)
    steps = [shading, stages, alpha, tests, fog]
    if "fog-before-texture" in planted:
        steps = [shading, fog, stages, alpha, tests]
    out = "".join(steps) + "    f_color = c;   // then GL blends and writes the colour\n"
    if "truncate-color" in key.planted:
        out += "    f_color = floor(f_color * 255.0) / 255.0;   // planted: truncation, not rounding\n"
    if _perspective_depth(key):
        out += "    gl_FragDepth = v_depth;\n"
    if key.depth_mode == "w":
        out += ("    float w = 1.0 / gl_FragCoord.w;   // perspective-correct w\n"
                "    gl_FragDepth = clamp((w - u_w_near) / (u_w_far - u_w_near), 0.0, 1.0);\n")
    return out


def fragment_shader(key: ProgramKey) -> str:
    decls, colour = _fragment_shading(key)
    src = [_HEADER]
    if key.depth_mode == "w":
        src.append("uniform float u_w_near;\nuniform float u_w_far;\n")
    src.append(decls)
    if _perspective_depth(key):
        src.append("in float v_depth;\n")
    src.append(glsl_fragment.fragment_declarations(key.fog, key.alpha_func, key.planted))
    src.append(texture_glsl.fragment_declarations(key.stages, key.planted))
    src.append("out vec4 f_color;\nvoid main() {\n" + fragment_main(key, colour) + "}\n")
    return "".join(src)


def _perspective_depth(key: ProgramKey) -> bool:
    return "perspective-depth" in key.planted and key.depth_mode == "z"


def sources(key: ProgramKey) -> tuple:
    """(vertex shader, fragment shader) for one fixed-function state."""
    if key.shading not in ("unlit", "flat", "gouraud", "phong"):
        raise ValueError(f"unknown shading {key.shading!r}")
    if (key.bump or key.envmap) and key.shading != "phong":
        raise ValueError("a bump or environment map needs phong shading")
    if key.envmap not in ("", "sphere", "cube", "sphere-bump"):
        raise ValueError(f"unknown environment mapping {key.envmap!r}")
    unknown = set(key.planted) - set(PLANTED)
    if unknown:
        raise ValueError(f"unknown planted bug(s) {sorted(unknown)}")
    if len(key.lights) > MAX_LIGHTS:
        raise ValueError(f"{len(key.lights)} lights exceeds {MAX_LIGHTS}")
    if key.program not in ("", "seed") or (key.program and key.shading != "gouraud"):
        raise ValueError(f"unknown program {key.program!r} (the lecture's program needs gouraud shading)")
    return vertex_shader(key), fragment_shader(key)
