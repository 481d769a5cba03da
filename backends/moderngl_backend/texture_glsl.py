"""GLSL for a draw's texture stages (docs/spec.md, "Texturing"), spliced into glsl.py's programs.

What GL does natively is left to GL: `texture()` on a sampler2D/sampler3D with the sampler's
filters, wrap modes and GL_TEXTURE_MAX_ANISOTROPY (the driver computes LOD and footprint from
its own 2×2-quad derivatives; EXT_texture_filter_anisotropic leaves the method to it). GL has no
ripmaps and no summed-area tables, so those are shader code: the ripmap levels sit in one atlas
texture and the shader selects and blends them itself from dFdx/dFdy; the summed-area table is
a float texture of running sums, read at the footprint rectangle's four corners (each corner a
bilinear read of the table, the exact integral of the piecewise-constant texels). Procedural
patterns are evaluated from the interpolated coordinates.
"""
from __future__ import annotations

from dataclasses import dataclass

WRAP = {"repeat": 0, "clamp": 1, "mirror": 2}
MAX_RIP_LEVELS = 13          # log2(4096) + 1 per axis


@dataclass(frozen=True)
class StageKey:
    """What shapes a stage's source: everything numeric is a uniform or a texture."""
    kind: str                 # 2d | 3d | cube (a direction, GL's face selection)
    coords: str               # uv | uvw | object | eye
    pattern: str = "none"     # procedural pattern, or none
    footprint: str = "mip"    # mip | ripmap | sat
    combine: str = "modulate"
    mip_filter: str = "none"  # ripmap's own level selection
    min_filter: str = "linear"
    mag_filter: str = "linear"
    wrap: tuple = ("repeat", "repeat", "repeat")

    @property
    def dims(self) -> int:
        return 2 if self.kind == "2d" else 3


# Planted texture bugs (planted.py): one change of the source or the sampler each.
PLANTED = ("affine-uv", "lod-plus-one", "nearest-mip", "clamp-for-repeat", "no-anisotropy", "texture-bias",
           "stage-clamp-late", "texcoord-range-8")


def _qualifier(planted) -> str:
    return "noperspective " if "affine-uv" in planted else ""


def vertex_declarations(stages, planted=()) -> str:
    if not stages:
        return ""
    out = []   # in_uv and in_uvw are declared with the other attributes (glsl.py)
    for i, st in enumerate(stages):
        out.append(f"uniform mat4 u_tex_transform{i};\n{_qualifier(planted)}out vec{st.dims} v_tc{i};\n")
    return "".join(out)


def vertex_body(stages) -> str:
    """Each stage's coordinates: the source as a row vector (c, 0…, 1) times its transform."""
    out = []
    for i, st in enumerate(stages):
        src = {"uv": "vec4(in_uv, 0.0, 1.0)", "uvw": "vec4(in_uvw, 1.0)",
               "object": "vec4(in_position.xyz / in_position.w, 1.0)",
               "eye": "vec4(p_view.xyz / p_view.w, 1.0)"}[st.coords]
        swz = "xyz" if st.dims == 3 else "xy"
        out.append(f"    v_tc{i} = ({src} * u_tex_transform{i}).{swz};\n")
    return "".join(out)


_COMMON = """
int tex_wrap(int i, int n, int mode) {
    if (mode == 0) return ((i % n) + n) % n;
    if (mode == 1) return clamp(i, 0, n - 1);
    int m = ((i % (2 * n)) + 2 * n) % (2 * n);
    return m < n ? m : 2 * n - 1 - m;
}
vec4 tex_combine(int op, vec4 c, vec4 t) {
    vec4 r;
    if (op == 0) r = t;
    else if (op == 1) r = c * t;
    else if (op == 2) r = vec4(mix(c.rgb, t.rgb, t.a), c.a);
    else r = vec4(c.rgb + t.rgb, c.a * t.a);
    return r;   // clamped by the caller, after each stage
}
"""

_PROCEDURAL = """
vec4 tex_pattern{i}(vec{n} p) {{
    vec{n} fp = p * u_tex_freq{i}.{swz};
    float t;
    {body}
    return mix(u_tex_color0_{i}, u_tex_color1_{i}, t);
}}
"""
_PATTERN_BODY = {
    "checker": "t = mod(dot(floor(fp), vec{n}(1.0)), 2.0);",
    "sine": "t = 0.5 + 0.5 * sin(6.283185307179586 * dot(fp, vec{n}(1.0)));",
    "rings": "t = 0.5 + 0.5 * sin(6.283185307179586 * length(fp.xy));",
}

_RIPMAP = """
uniform sampler2D u_tex{i};            // the atlas of ripmap levels (a, b)
uniform ivec2 u_rip_size{i};           // level (0, 0)
uniform int u_rip_ox{i}[%d];
uniform int u_rip_oy{i}[%d];
uniform ivec2 u_rip_count{i};
vec4 rip_fetch{i}(int a, int b, int x, int y) {{
    int w = max(1, u_rip_size{i}.x >> a), h = max(1, u_rip_size{i}.y >> b);
    return texelFetch(u_tex{i}, ivec2(u_rip_ox{i}[a] + tex_wrap(x, w, {ws}), u_rip_oy{i}[b] + tex_wrap(y, h, {wt})), 0);
}}
vec4 rip_level{i}(int a, int b, vec2 uv, bool linear) {{
    vec2 size = vec2(max(1, u_rip_size{i}.x >> a), max(1, u_rip_size{i}.y >> b));
    vec2 st = uv * size;
    if (!linear) {{
        ivec2 ij = ivec2(floor(st));
        return rip_fetch{i}(a, b, ij.x, ij.y);
    }}
    st -= 0.5;
    ivec2 ij = ivec2(floor(st));
    vec2 f = st - vec2(ij);
    return mix(mix(rip_fetch{i}(a, b, ij.x, ij.y), rip_fetch{i}(a, b, ij.x + 1, ij.y), f.x),
               mix(rip_fetch{i}(a, b, ij.x, ij.y + 1), rip_fetch{i}(a, b, ij.x + 1, ij.y + 1), f.x), f.y);
}}
vec4 tex_lookup{i}(vec2 uv) {{
    vec2 dx = dFdx(uv) * vec2(u_rip_size{i}), dy = dFdy(uv) * vec2(u_rip_size{i});
    float la = log2(max(max(abs(dx.x), abs(dy.x)), 1e-30));
    float lb = log2(max(max(abs(dx.y), abs(dy.y)), 1e-30));
    bool linear = max(la, lb) > 0.0 ? {min_linear} : {mag_linear};
    int na = u_rip_count{i}.x - 1, nb = u_rip_count{i}.y - 1;
    {select}
}}
""" % (MAX_RIP_LEVELS, MAX_RIP_LEVELS)
_RIP_SELECT = {
    "none": "return rip_level{i}(0, 0, uv, linear);",
    "nearest": ("int a = clamp(int(ceil(la + 0.5)) - 1, 0, na), b = clamp(int(ceil(lb + 0.5)) - 1, 0, nb);\n"
                "    return rip_level{i}(a, b, uv, linear);"),
    "linear": ("float ca = clamp(la, 0.0, float(na)), cb = clamp(lb, 0.0, float(nb));\n"
               "    int a1 = int(floor(ca)), b1 = int(floor(cb));\n"
               "    int a2 = min(a1 + 1, na), b2 = min(b1 + 1, nb);\n"
               "    float fa = ca - float(a1), fb = cb - float(b1);\n"
               "    return mix(mix(rip_level{i}(a1, b1, uv, linear), rip_level{i}(a1, b2, uv, linear), fb),\n"
               "               mix(rip_level{i}(a2, b1, uv, linear), rip_level{i}(a2, b2, uv, linear), fb), fa);"),
}

_SAT = """
uniform sampler2D u_tex{i};            // running sums: texel (i, j) = sum of [0, i) x [0, j), x255
uniform ivec2 u_sat_size{i};           // the texture's size (the table is one larger; 2x for mirror)
vec4 sat_read{i}(float x, float y) {{
    ivec2 n = textureSize(u_tex{i}, 0) - 1;
    int x0 = clamp(int(floor(x)), 0, n.x - 1), y0 = clamp(int(floor(y)), 0, n.y - 1);
    float fx = x - float(x0), fy = y - float(y0);
    return mix(mix(texelFetch(u_tex{i}, ivec2(x0, y0), 0), texelFetch(u_tex{i}, ivec2(x0 + 1, y0), 0), fx),
               mix(texelFetch(u_tex{i}, ivec2(x0, y0 + 1), 0), texelFetch(u_tex{i}, ivec2(x0 + 1, y0 + 1), 0), fx), fy);
}}
vec4 sat_integral{i}(float x, float y) {{
    vec2 n = vec2(textureSize(u_tex{i}, 0) - 1);
    {integral}
}}
vec4 tex_lookup{i}(vec2 uv) {{
    vec2 size = vec2(u_sat_size{i});
    vec2 dx = dFdx(uv) * size, dy = dFdy(uv) * size;
    vec2 h = max(0.5 * (abs(dx) + abs(dy)), vec2(0.5));
    vec2 c = uv * size;
    vec4 s = sat_integral{i}(c.x + h.x, c.y + h.y) - sat_integral{i}(c.x - h.x, c.y + h.y)
           - sat_integral{i}(c.x + h.x, c.y - h.y) + sat_integral{i}(c.x - h.x, c.y - h.y);
    return s / (4.0 * h.x * h.y * 255.0);
}}
"""
_SAT_PERIODIC = """float qx = floor(x / n.x), qy = floor(y / n.y);
    float rx = x - n.x * qx, ry = y - n.y * qy;
    return sat_read{i}(rx, ry) + qx * sat_read{i}(n.x, ry) + qy * sat_read{i}(rx, n.y) + qx * qy * sat_read{i}(n.x, n.y);"""
_SAT_CLAMP = """float cx = clamp(x, 0.0, n.x), cy = clamp(y, 0.0, n.y);
    float ex = x - cx, ey = y - cy;
    float col = x < 0.0 ? 0.0 : n.x - 1.0, row = y < 0.0 ? 0.0 : n.y - 1.0;
    vec4 corner = sat_read{i}(col + 1.0, row + 1.0) - sat_read{i}(col, row + 1.0) - sat_read{i}(col + 1.0, row) + sat_read{i}(col, row);
    return sat_read{i}(cx, cy) + ex * (sat_read{i}(col + 1.0, cy) - sat_read{i}(col, cy))
         + ey * (sat_read{i}(cx, row + 1.0) - sat_read{i}(cx, row)) + ex * ey * corner;"""

COMBINE = {"replace": 0, "modulate": 1, "decal": 2, "add": 3}


def fragment_declarations(stages, planted=()) -> str:
    if not stages:
        return ""
    out = [_COMMON]
    bias = ", 1.0" if "lod-plus-one" in planted else ""
    for i, st in enumerate(stages):
        n = st.dims
        out.append(f"{_qualifier(planted)}in vec{n} v_tc{i};\n")
        if st.pattern != "none":
            out.append(f"uniform vec3 u_tex_freq{i};\nuniform vec4 u_tex_color0_{i};\nuniform vec4 u_tex_color1_{i};\n")
            out.append(_PROCEDURAL.format(i=i, n=n, swz="xyz"[:n], body=_PATTERN_BODY[st.pattern].format(n=n)))
            out.append(f"vec4 tex_lookup{i}(vec{n} p) {{ return tex_pattern{i}(p); }}\n")
        elif st.footprint == "ripmap":
            select = _RIP_SELECT[st.mip_filter].format(i=i)
            out.append(_RIPMAP.format(i=i, ws=WRAP[st.wrap[0]], wt=WRAP[st.wrap[1]], select=select,
                                      min_linear=str(st.min_filter == "linear").lower(),
                                      mag_linear=str(st.mag_filter == "linear").lower()))
        elif st.footprint == "sat":
            body = (_SAT_CLAMP if st.wrap[0] == "clamp" else _SAT_PERIODIC).format(i=i)
            out.append(_SAT.format(i=i, integral=body))
        else:
            sampler = {"2d": "sampler2D", "3d": "sampler3D", "cube": "samplerCube"}[st.kind]
            out.append(f"uniform {sampler} u_tex{i};\n"
                       f"vec4 tex_lookup{i}(vec{n} p) {{ return texture(u_tex{i}, p{bias}); }}\n")
    return "".join(out)


def fragment_apply(stages, planted=()) -> str:
    """Statements that combine every stage into `c`, the shaded colour so far, each result
    clamped to [0, 1] before the next stage (and before the alpha test and fog) reads it."""
    lines = []
    for i, st in enumerate(stages):
        tc = f"clamp(v_tc{i}, -8.0, 8.0)" if "texcoord-range-8" in planted else f"v_tc{i}"   # planted: range ±8
        combined = f"tex_combine({COMBINE[st.combine]}, c, tex_lookup{i}({tc}))"
        if "stage-clamp-late" in planted and i == len(stages) - 1:
            lines.append(f"    c = {combined};   // planted: the last combine left unclamped\n")
        else:
            lines.append(f"    c = clamp({combined}, 0.0, 1.0);   // texture stage {i}\n")
    if stages and "texture-bias" in planted:
        lines.append("    c = clamp(c + 1.0 / 255.0, 0.0, 1.0);   // planted: one step up\n")
    return "".join(lines)
