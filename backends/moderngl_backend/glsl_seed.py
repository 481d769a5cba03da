"""The lecture's shader program (docs/spec.md, "The lecture's program") as the shading step of
the generated GLSL.

Its vertex shader, as written, computes Diff, Spec and the texture coordinate; its pixel
shader's `texture(u, v)·Diff + Spec` (the sampler trilinear, bound like every texture by
textures.py) is the draw's shaded colour, which then goes on through the same fragment order
as every draw — texture stages, alpha test, fog (glsl.py, `fragment_main`).
"""
from __future__ import annotations

VERTEX_DECLARATIONS = """
// The lecture's vertex shader (docs/spec.md, "The lecture's program"), as written.
uniform vec3 u_light_vec[1];   // L = -lightDir in view space
uniform vec3 u_light_color[1]; // I_a = I_d = I_s
uniform float u_ka;
uniform float u_kd;
uniform float u_ks;
out vec3 v_diff;
out vec3 v_spec;
out vec2 v_tex;
"""

_VERTEX_BODY = """    vec3 P = p_view.xyz / p_view.w;
    vec3 N = normalize(in_normal * mat3(u_modelview));
    vec3 L = u_light_vec[0];
    vec3 R = normalize(2.0 * dot(N, L) * N - L);
    vec3 V = -normalize(P);
    vec3 I = u_light_color[0];
    v_diff = clamp(I * u_ka + I * u_kd * max(0.0, dot(N, L)), 0.0, 1.0);
    v_spec = clamp(I * u_ks * pow(max(0.0, dot(R, V)), {exponent}), 0.0, 1.0);
    v_tex = in_uv;
"""

FRAGMENT_DECLARATIONS = """
// The lecture's pixel shader: tex2D(Sampler, Tex) * Diff + Spec, the sampler trilinear.
uniform sampler2D u_tex;
in vec3 v_diff;
in vec3 v_spec;
in vec2 v_tex;
vec4 seed_colour() {
    vec4 t = texture(u_tex, v_tex);
    return vec4(clamp(t.rgb * v_diff + v_spec, 0.0, 1.0), t.a);
}
"""

COLOUR = "seed_colour()"


def vertex_body(planted: tuple) -> str:
    return _VERTEX_BODY.format(exponent="16.0" if "seed-exponent-16" in planted else "8.0")
