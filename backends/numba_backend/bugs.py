"""The planted bugs of the numba backend, switched one way: by name, as one bit of `plant`.

`NumbaBackend(bug="fog-inverted")` (or a planted class of planted.py, which names its bug) sets
one bit; the Python stages ask `backend.has(name)` and every kernel reads the same integer
(`plant & BIT`), so a variant costs no extra compile. 0 is the correct renderer. Each bug's
constant (1/64 pixel, half a sample, exponent 16, …) lives with the code it changes.
"""
from __future__ import annotations

BUGS = (
    "bottom-right-fill", "edge-cracks", "edge-double-hits", "first-provoking-vertex",
    "affine-interpolation", "transposed-matrices", "depth-func-off-by-one", "no-phong-renormalize",
    "truncated-color", "modelview-normals", "perspective-depth", "coverage-epsilon",
    "ungated-specular", "specular-times-material", "fog-inverted", "premultiplied-as-straight",
    "stencil-incr-wraps", "stencil-depth-off-is-fail", "supersample-half-sample-off",
    "affine-uv", "mip-level-off-by-one", "nearest-between-levels", "clamp-for-repeat",
    "anisotropy-ignored", "texture-color-bias", "bump-dv-sign", "lod-reversed",
    "cube-faces-swapped", "world-space-reflection", "seed-exponent-16",
    # where stages meet (only a scene of two families shows them)
    "fog-before-texture", "combine-unclamped", "alpha-before-texture",
)
BIT = {name: 1 << i for i, name in enumerate(BUGS)}

# the bits the kernels test (module constants: numba folds them into the compiled code)
AFFINE = BIT["affine-interpolation"]
NO_RENORMALIZE = BIT["no-phong-renormalize"]
TRUNCATE = BIT["truncated-color"]
PERSPECTIVE_DEPTH = BIT["perspective-depth"]
UNGATED_SPECULAR = BIT["ungated-specular"]
SPECULAR_TIMES_MATERIAL = BIT["specular-times-material"]
FOG_INVERTED = BIT["fog-inverted"]
PREMULT_AS_STRAIGHT = BIT["premultiplied-as-straight"]
INCR_WRAPS = BIT["stencil-incr-wraps"]
DEPTH_OFF_IS_FAIL = BIT["stencil-depth-off-is-fail"]
AFFINE_UV = BIT["affine-uv"]
TEXTURE_BIAS = BIT["texture-color-bias"]
DV_SIGN = BIT["bump-dv-sign"]
FOG_BEFORE_TEXTURE = BIT["fog-before-texture"]
COMBINE_UNCLAMPED = BIT["combine-unclamped"]
ALPHA_BEFORE_TEXTURE = BIT["alpha-before-texture"]


def bits(bug: str | None) -> int:
    """The `plant` integer of one named bug (None: the correct renderer)."""
    if bug is None:
        return 0
    if bug not in BIT:
        raise ValueError(f"unknown planted bug {bug!r} (known: {', '.join(BUGS)})")
    return BIT[bug]
