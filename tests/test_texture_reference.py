"""The reference's texturing against closed-form results (docs/spec.md, "Texturing"): texel
selection and wrap, bilinear weights, level selection, the anisotropic sample count, the
summed-area rectangle from four reads, procedural formulas, the exact footprint of a known
mapping and perspective-correct coordinates; never against a backend.
"""
import numpy as np
import pytest

from conformance.contract.precision import Precision
from conformance.contract.scene import Draw, Mesh, Pass, Scene, Target
from conformance.contract.texture import Sampler, Texture, TextureStage
from reference import render
from reference import texture as RT
from reference import texture_sampling as TS


def _prep(texels, **sampler):
    texels = np.asarray(texels, np.uint8)
    h, w = texels.shape[:2]
    mip = sampler.pop("mipmaps", "none")
    tex = Texture(name="t", size=(w, h), texels=texels, mipmaps=mip)
    tex._validate("t")
    smp = Sampler(texture="t", **sampler)
    smp._validate("s")
    return TS.Prepared(tex, smp)


def _ramp(w, h=1):
    """Texel i has red = 10·i + 1 (so every texel is distinct)."""
    t = np.zeros((h, w, 4), np.uint8)
    t[..., 0] = 10 * np.arange(w)[None, :] + 1 + 100 * np.arange(h)[:, None]
    t[..., 3] = 255
    return t


def _look(prep, u, v, scale=1e-3):
    coords = np.array([[u, v]], float)
    J = np.array([[[scale, 0.0], [0.0, scale]]])          # a tiny footprint: magnification
    return TS.lookup(np, prep, coords, J, np.zeros(1))[0] * 255


@pytest.mark.parametrize("mode, index, expected", [
    ("repeat", -1, 3), ("repeat", 5, 1), ("clamp", -3, 0), ("clamp", 9, 3),
    ("mirror", -1, 0), ("mirror", 4, 3), ("mirror", 5, 2), ("mirror", 8, 0), ("mirror", -5, 3)])
def test_wrap_index(mode, index, expected):
    assert TS.wrap_index(np, np.array([index]), 4, mode)[0] == expected


def test_nearest_takes_the_texel_containing_the_point():
    prep = _prep(_ramp(4), min_filter="nearest", mag_filter="nearest")
    assert _look(prep, 0.30, 0.5)[0] == pytest.approx(11)        # 0.30·4 = 1.2 → texel 1
    assert _look(prep, 0.2499, 0.5)[0] == pytest.approx(1)
    assert _look(prep, 1.30, 0.5)[0] == pytest.approx(11)        # repeat


def test_bilinear_weights_from_texel_centres():
    prep = _prep(_ramp(4))
    # u·4 − ½ = 1.25: texels 1 and 2 weighted 0.75, 0.25
    assert _look(prep, 1.75 / 4, 0.5)[0] == pytest.approx(0.75 * 11 + 0.25 * 21)
    # at a texel centre exactly that texel
    assert _look(prep, 2.5 / 4, 0.5)[0] == pytest.approx(21)
    # clamp: left of the first centre the first texel alone
    prep = _prep(_ramp(4), wrap=("clamp", "clamp", "repeat"))
    assert _look(prep, 0.05, 0.5)[0] == pytest.approx(1)


def test_level_selection_nearest_and_trilinear():
    # every level one flat value: 0, 50, 100 for levels 0, 1, 2 of a 4x4 texture
    base = np.zeros((4, 4, 4), np.uint8)
    levels = [np.full((2, 2, 4), 50, np.uint8), np.full((1, 1, 4), 100, np.uint8)]
    coords = np.array([[0.5, 0.5]] * 4)
    rho = np.array([1.2, 2.0, 2.9, 8.0])                  # λ = 0.26, 1, 1.54, 3
    J = np.zeros((4, 2, 2))
    J[:, 0, 0] = rho / 4
    J[:, 1, 1] = rho / 4
    near = _prep(base, mip_filter="nearest", mipmaps=levels)
    got = TS.lookup(np, near, coords, J, np.zeros(4))[:, 0] * 255
    assert got == pytest.approx([0, 50, 100, 100])        # ⌈λ + ½⌉ − 1, clamped
    lin = _prep(base, mip_filter="linear", mipmaps=levels)
    got = TS.lookup(np, lin, coords, J, np.zeros(4))[:, 0] * 255
    lam = np.log2(rho)
    assert got == pytest.approx([50 * lam[0], 50, 50 + 50 * (lam[2] - 1), 100])


def test_auto_mipmap_is_the_box_average_rounded():
    tex = Texture(name="t", size=(2, 2), texels=[[[0, 0, 0, 255], [255, 0, 0, 255]],
                                                  [[0, 3, 0, 255], [0, 0, 0, 255]]], mipmaps="auto")
    tex._validate("t")
    chain = TS.mip_chain(tex)
    assert len(chain) == 2
    assert chain[1][0, 0] * 255 == pytest.approx([64, 1, 0, 255])     # 63.75 → 64, 0.75 → 1


def test_anisotropic_uses_the_shorter_axis_and_n_samples():
    """A footprint 8 texels long, 1 wide: 8 samples along it at level 0 (max 16), 4 at level 1
    (max 4: the level rises until 4 samples cover the length)."""
    t = _ramp(16, 16)
    coords = np.array([[0.5, 0.5]])
    J = np.array([[[8 / 16, 0.0], [0.0, 1 / 16]]])
    mip = _prep(t, mip_filter="linear", mipmaps="auto", max_anisotropy=16)
    got = TS.lookup(np, mip, coords, J, np.zeros(1))[0]
    iso = _prep(t, mip_filter="linear", mipmaps="auto")
    offsets = (np.arange(8) + 0.5) / 8 - 0.5
    expect = np.mean([TS.lookup(np, iso, coords + [[o * 0.5, 0.0]], np.array([[[1 / 16, 0], [0, 1 / 16]]]),
                                np.zeros(1))[0] for o in offsets], axis=0)
    assert got == pytest.approx(expect)
    capped = _prep(t, mip_filter="linear", mipmaps="auto", max_anisotropy=4)
    got = TS.lookup(np, capped, coords, J, np.zeros(1))[0]
    level1 = np.array([[[2 / 16, 0], [0, 2 / 16]]])          # ρ = 2: λ = 1
    offsets = (np.arange(4) + 0.5) / 4 - 0.5
    expect = np.mean([TS.lookup(np, iso, coords + [[o * 0.5, 0.0]], level1, np.zeros(1))[0] for o in offsets], axis=0)
    assert got == pytest.approx(expect)


def test_summed_area_rectangle_from_four_reads():
    """The mean over texels [1, 3) × [0, 2) of a 4x2 texture, by the table and by hand."""
    t = _ramp(4, 2)
    prep = _prep(t, footprint="sat")
    table = prep.sat
    assert table[2, 3, 0] - table[0, 3, 0] - table[2, 1, 0] + table[0, 1, 0] == pytest.approx(
        t[0:2, 1:3, 0].astype(float).sum() / 255)
    coords = np.array([[2.0 / 4, 1.0 / 2]])                 # centre of the rectangle
    J = np.array([[[2.0 / 4, 0.0], [0.0, 2.0 / 2]]])        # half-sides 1 texel along s and t
    got = TS.lookup(np, prep, coords, J, np.zeros(1))[0, 0] * 255
    assert got == pytest.approx(t[0:2, 1:3, 0].astype(float).mean())
    # straddling the edge with repeat: texels 3 and 0
    coords = np.array([[0.0, 0.5]])
    J = np.array([[[1.0 / 4, 0.0], [0.0, 2.0 / 2]]])
    got = TS.lookup(np, prep, coords, J, np.zeros(1))[0, 0] * 255
    assert got == pytest.approx(t[:, [3, 0], 0].astype(float).mean())


def test_procedural_formulas():
    tex = Texture(name="p", pattern="sine", frequency=(2.0, 0.0, 0.0),
                  colors=((0, 0, 0, 1), (1, 1, 1, 1)))
    tex._validate("t")
    got = TS.procedural(np, tex, np.array([[0.125, 0.3]]))[0]
    assert got[0] == pytest.approx(0.5 + 0.5 * np.sin(2 * np.pi * 0.25))
    chk = Texture(name="c", pattern="checker", frequency=(2.0, 2.0, 0.0))
    chk._validate("t")
    assert TS.procedural(np, chk, np.array([[0.6, 0.1], [0.6, 0.6]]))[:, 0] == pytest.approx([1.0, 0.0])


def test_footprint_is_the_exact_jacobian_of_perspective_correct_coordinates():
    """A floor seen in perspective: u = x_view/z … the jacfwd Jacobian equals the analytic one."""
    # triangle in clip space with w = z (a perspective camera), uv = (x_view, z_view)
    verts = np.array([[-1.0, -1.0, 2.0], [1.0, -1.0, 2.0], [1.0, -1.0, 4.0]])     # x, y, z view
    clip = np.stack([verts[:, 0], verts[:, 1], verts[:, 2] * 0.5, verts[:, 2]], axis=1)
    cverts = np.stack([verts[:, 0], verts[:, 2]], axis=1)
    minv = RT._inverse_rows(clip)[None]
    W = H = 64
    xy = np.array([[40.5, 50.5]])
    coords, J = RT.footprint(xy, minv, cverts[None], (W, H))
    # analytic: the floor y = −1: window y ↦ ndc_y = −1/z ⇒ z = −1/ndc_y; x_view = ndc_x · z
    ndc = np.array([2 * xy[0, 0] / W - 1, 1 - 2 * xy[0, 1] / H])
    z = -1.0 / ndc[1]
    assert coords[0] == pytest.approx([ndc[0] * z, z])
    dz_dy = (1.0 / ndc[1] ** 2) * (-2.0 / H)                 # d(−1/n)/dn · dn/dy
    assert J[0, 1, 1] == pytest.approx(dz_dy)
    assert J[0, 0, 0] == pytest.approx(z * 2.0 / W)
    assert J[0, 1, 0] == pytest.approx(0.0, abs=1e-12)


def _quad_scene(sampler, texels, uvs, positions, projection):
    tex = Texture(name="t", size=texels.shape[1::-1], texels=texels)
    mesh = Mesh(positions=positions, uvs=uvs, indices=[0, 1, 2, 0, 2, 3])
    stage = TextureStage(sampler=sampler, combine="replace")
    return Scene(target=Target(width=16, height=16), textures=(tex,),
                 passes=(Pass(projection=projection, draws=(Draw(mesh=mesh, stages=(stage,)),)),))


def test_textured_quad_shows_the_texture_one_texel_per_pixel():
    """A full-window quad with a 16x16 texture, nearest: pixel (i, j) shows texel (i, 15 − j)."""
    rng = np.random.default_rng(3)
    texels = rng.integers(0, 256, (16, 16, 4)).astype(np.uint8)
    texels[..., 3] = 255
    sc = _quad_scene(Sampler(texture="t", min_filter="nearest", mag_filter="nearest"), texels,
                     [[0, 0], [1, 0], [1, 1], [0, 1]], [[-1, -1, 0.5], [1, -1, 0.5], [1, 1, 0.5], [-1, 1, 0.5]],
                     np.eye(4).tolist())
    exp = render(sc, Precision())
    assert np.array_equal(np.rint(exp.color * 255).astype(np.uint8), texels[::-1])


def test_perspective_correct_not_affine():
    """A quad receding in depth: the texel boundary u = ½ falls where 1/w interpolation puts it."""
    texels = np.zeros((1, 2, 4), np.uint8)
    texels[0, 1] = 255
    near, far = 1.0, 3.0
    pos = [[-near, -near, near], [far, -far, far], [far, far, far], [-near, near, near]]
    proj = np.diag([1.0, 1.0, 0.25, 0.0])
    proj[2, 3] = 1.0                                        # w = z
    sc = _quad_scene(Sampler(texture="t", min_filter="nearest", mag_filter="nearest",
                             wrap=("clamp", "clamp", "clamp")), texels, [[0, 0], [1, 0], [1, 1], [0, 1]], pos,
                     proj.tolist())
    exp = render(sc, Precision())
    row = exp.color[8, :, 0]
    # u = ½ where the edge parameter t satisfies (t/far)/((1−t)/near + t/far) = ½ ⇒ t = far/(near+far)
    t = far / (near + far)
    x_ndc = -1.0 + 2.0 * t                               # ndc x runs linearly from −1 to 1 along the quad
    boundary = (x_ndc + 1) / 2 * 16
    first_white = int(np.argmax(row > 0.5))
    assert abs(first_white + 0.5 - boundary) < 1.0
