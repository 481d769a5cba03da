"""The fragment family's part of the generated GLSL: fog and the alpha test, which the GL core
profile no longer has as fixed-function state (docs/backends.md, "Fog, alpha test").

Both are written into the fragment shader as the compatibility profile defined them, at their
places in the spec's one fragment order (glsl.py, `fragment_main`): the alpha test discards the
fragment unless `alpha FUNC ref` on the textured colour (before the stencil and depth tests,
which a discard precedes); fog mixes C = f·C_s + (1 − f)·C_f on RGB only (never alpha), after the
tests, with f clamped to [0, 1] from the eye distance |z_view|, passed from the vertex shader as
a smooth varying (so interpolated perspective-correctly, like every attribute).
"""
from __future__ import annotations

ALPHA_OPS = {"never": None, "less": "<", "equal": "==", "lequal": "<=", "greater": ">",
             "notequal": "!=", "gequal": ">=", "always": None}
FOG_FACTORS = {"linear": "(u_fog_end - z) / (u_fog_end - u_fog_start)",
               "exp": "exp(-u_fog_density * z)",
               "exp2": "exp(-(u_fog_density * z) * (u_fog_density * z))"}

_FOG = """in float v_eye;
uniform vec3 u_fog_color;
uniform float u_fog_start;
uniform float u_fog_end;
uniform float u_fog_density;
// fog on RGB: f from the eye distance, clamped; alpha is never fogged
vec3 fog_rgb(vec3 rgb) {{
    float z = v_eye;
    float f = clamp({factor}, 0.0, 1.0);
{planted}    return f * rgb + (1.0 - f) * u_fog_color;
}}
"""


def vertex_declarations(fog: str) -> str:
    return "out float v_eye;\n" if fog != "none" else ""


def vertex_body(fog: str) -> str:
    return "    v_eye = abs(p_view.z / p_view.w);   // fog's eye distance\n" if fog != "none" else ""


def fragment_declarations(fog: str, alpha_func: str, planted: tuple = ()) -> str:
    out = ""
    if fog != "none":
        inverted = "    f = 1.0 - f;   // planted: fog factor inverted\n" if "fog-inverted" in planted else ""
        out += _FOG.format(factor=FOG_FACTORS[fog], planted=inverted)
    if ALPHA_OPS[alpha_func]:
        out += "uniform float u_alpha_ref;\n"
    return out


def alpha_test(alpha_func: str, colour: str = "c") -> str:
    """The alpha test's statement on the variable `colour` (the colour after texturing)."""
    if alpha_func == "never":
        return "    discard;   // alpha test: never\n"
    if ALPHA_OPS[alpha_func]:
        return f"    if (!({colour}.a {ALPHA_OPS[alpha_func]} u_alpha_ref)) discard;   // alpha test\n"
    return ""


def fog(fog_mode: str) -> str:
    """The fog statement on `c` (after the stencil and depth tests, before blending)."""
    if fog_mode == "none":
        return ""
    return "    c.rgb = fog_rgb(c.rgb);   // fog: RGB only\n"
