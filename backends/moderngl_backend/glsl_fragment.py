"""The fragment family's part of the generated GLSL: fog and the alpha test, which the GL core
profile no longer has as fixed-function state (docs/backends.md, "Fog, alpha test").

Both are written into the fragment shader as the compatibility profile defined them: the
alpha test discards the fragment unless `alpha FUNC ref` (before the stencil and depth tests,
which a discard precedes), fog mixes C = f·C_s + (1 − f)·C_f on RGB with f clamped to [0, 1]
from the eye distance |z_view|, passed from the vertex shader as a smooth varying (so
interpolated perspective-correctly, like every attribute).
"""
from __future__ import annotations

ALPHA_OPS = {"never": None, "less": "<", "equal": "==", "lequal": "<=", "greater": ">",
             "notequal": "!=", "gequal": ">=", "always": None}
FOG_FACTORS = {"linear": "(u_fog_end - z) / (u_fog_end - u_fog_start)",
               "exp": "exp(-u_fog_density * z)",
               "exp2": "exp(-(u_fog_density * z) * (u_fog_density * z))"}


def vertex_declarations(fog: str) -> str:
    return "out float v_eye;\n" if fog != "none" else ""


def vertex_body(fog: str) -> str:
    return "    v_eye = abs(p_view.z / p_view.w);   // fog's eye distance\n" if fog != "none" else ""


def fragment_declarations(fog: str, alpha_func: str) -> str:
    out = ""
    if fog != "none":
        out += ("in float v_eye;\nuniform vec3 u_fog_color;\nuniform float u_fog_start;\n"
                "uniform float u_fog_end;\nuniform float u_fog_density;\n")
    if ALPHA_OPS[alpha_func]:
        out += "uniform float u_alpha_ref;\n"
    return out


def fragment_body(fog: str, alpha_func: str, planted: tuple = ()) -> str:
    """Statements after `f_color` holds the clamped shaded colour."""
    out = ""
    if alpha_func == "never":
        out += "    discard;   // alpha test: never\n"
    elif ALPHA_OPS[alpha_func]:
        out += f"    if (!(f_color.a {ALPHA_OPS[alpha_func]} u_alpha_ref)) discard;   // alpha test\n"
    if fog != "none":
        f = FOG_FACTORS[fog]
        out += f"    float z = v_eye;\n    float f = clamp({f}, 0.0, 1.0);\n"
        if "fog-inverted" in planted:
            out += "    f = 1.0 - f;   // planted: fog factor inverted\n"
        out += "    f_color.rgb = f * f_color.rgb + (1.0 - f) * u_fog_color;\n"
    return out
