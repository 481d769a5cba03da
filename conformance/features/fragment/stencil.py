"""§Stencils: stencil.ops — compare functions with reference and read mask, every operation
(keep, zero, replace, incr and decr saturating, invert, incr_wrap and decr_wrap) on sfail,
dpfail and dppass, the write mask, and stencil clears.

The stencil buffer is made visible by a last pass that keeps it and reads it bit by bit:
eight full-window quads, quad b drawn only where bit b is set (func equal, ref 255, read mask
1 << b) and adding 2^b/255 to red, so the red channel of the image *is* stencil/255, exactly.
"""
from __future__ import annotations

from hypothesis import strategies as st

from conformance.contract.fragment import COMPARE_FUNCS, STENCIL_OPS, Blend, Stencil
from conformance.features import build as b
from conformance.features.strategies import floats

ADD = Blend(enabled=True, src_rgb="one", dst_rgb="one", src_alpha="one", dst_alpha="zero")


def readout_pass():
    """The pass that writes stencil/255 into red (colour cleared, stencil and depth kept)."""
    draws = [b.make_draw(b.rect_mesh(-1, -1, 1, 1, 0.5, (2 ** k / 255.0, 0.0, 0.0, 1.0)), depth_test=False,
                         blend=ADD, stencil=Stencil(test=True, func="equal", ref=255, read_mask=1 << k))
             for k in range(8)]
    draws.insert(0, b.make_draw(b.rect_mesh(-1, -1, 1, 1, 0.5, (0.0, 0.25, 0.5, 1.0)), depth_test=False))
    return b.make_pass(draws, clear=("color",))


def stencil_scene(size, draws, fid, name=None, clear_stencil=0, **target):
    """`draws` (one pass, all buffers cleared) followed by the read-out pass."""
    return b.make_passes_scene(size, [b.make_pass(draws), readout_pass()], stencil_bits=8,
                               clear_stencil=clear_stencil, meta=b.meta(fid, name), **target)


def _rects(n, z=0.5, color=b.WHITE):
    """n overlapping rectangles stepping right and down: the overlap count climbs to n."""
    return [b.rect_mesh(-0.9 + 0.25 * k, -0.9 + 0.25 * k, 0.1 + 0.25 * k, 0.1 + 0.25 * k, z, color) for k in range(n)]


def ops_directed(size):
    fid = "stencil.ops"
    out = []

    def add(name, draws, **kw):
        out.append((name, stencil_scene(size, draws, fid, name, **kw)))

    # every operation on dppass, drawn three times overlapping, from a clear value near each end
    for op in STENCIL_OPS:
        for clear in (1, 254):
            add(f"dppass_{op}_three_overlaps_clear_{clear}",
                [b.make_draw(m, depth_test=False, stencil=Stencil(test=True, ref=77, dppass=op)) for m in _rects(3)],
                clear_stencil=clear)
    # sfail and dpfail: a failing stencil compare and a failing depth test take their own op
    for op in STENCIL_OPS:
        add(f"sfail_{op}", [b.make_draw(m, depth_test=False, stencil=Stencil(test=True, func="never", ref=9, sfail=op))
                            for m in _rects(2)], clear_stencil=100)
        near, far = _rects(1, z=0.2)[0], b.rect_mesh(-0.5, -0.5, 0.9, 0.9, 0.6, b.shade_of(b.WHITE, 0.6))
        add(f"dpfail_{op}", [b.make_draw(near), b.make_draw(far, stencil=Stencil(test=True, ref=9, dpfail=op,
                                                                                  dppass="incr"))],
            clear_stencil=100)
    # compare functions against ref through a read mask, after a replace pattern
    pattern = [b.make_draw(m, depth_test=False, stencil=Stencil(test=True, ref=v, dppass="replace"))
               for m, v in zip(_rects(3), (0x0F, 0x35, 0xF0))]
    for func in COMPARE_FUNCS:
        probe = b.make_draw(b.rect_mesh(-1, -1, 1, 1, 0.5, b.WHITE), depth_test=False,
                            stencil=Stencil(test=True, func=func, ref=0x35, read_mask=0x3C, dppass="incr_wrap",
                                            sfail="invert"))
        add(f"func_{func}_ref_0x35_read_mask_0x3C", pattern + [probe])
    # write mask: only the masked bits change
    for mask in (0x00, 0x0F, 0xAA, 0xFF):
        add(f"write_mask_{mask:#04x}", [b.make_draw(m, depth_test=False,
                                                    stencil=Stencil(test=True, ref=0xC3, dppass="invert", write_mask=mask))
                                        for m in _rects(2)], clear_stencil=0x5A)
    # the ends: references 0 and 255, an empty read mask (every value compares as 0), clears at 0 and 255
    for ref, read_mask, clear in ((0, 255, 0), (255, 255, 255), (255, 0, 0x5A), (0, 0, 255)):
        probe = [b.make_draw(m, depth_test=False, stencil=Stencil(test=True, func=f, ref=ref, read_mask=read_mask,
                                                                  dppass="incr", sfail="decr"))
                 for m, f in zip(_rects(2), ("equal", "less"))]
        add(f"ref_{ref}_read_mask_{read_mask}_clear_{clear}", probe, clear_stencil=clear)
    # clears: the clear value itself, and a pass that keeps the stencil of the one before
    add("clear_value_0x81_untouched", [], clear_stencil=0x81)
    keep_pass = b.make_pass([b.make_draw(m, depth_test=False, stencil=Stencil(test=True, dppass="incr")) for m in _rects(2)],
                            clear=("color", "depth"))
    first = b.make_pass([b.make_draw(m, depth_test=False, stencil=Stencil(test=True, dppass="incr")) for m in _rects(3)])
    out.append(("stencil_kept_between_passes",
                b.make_passes_scene(size, [first, keep_pass, readout_pass()], stencil_bits=8,
                                    meta=b.meta(fid, "stencil_kept_between_passes"))))
    return out


@st.composite
def ops_strategy(draw, size):
    """A clear value and 1–4 draws (triangle or rectangle, depth test random) each with its own
    compare function, reference, masks and operations; then the read-out pass. Shrinks to one
    triangle with one operation."""
    draws = []
    for i in range(draw(st.integers(1, 4))):
        x0, y0 = draw(floats(-0.9, 0.1)), draw(floats(-0.9, 0.1))
        x1, y1 = x0 + draw(floats(0.5, 0.9)), y0 + draw(floats(0.5, 0.9))
        z = draw(floats(0.1, 0.9))
        corners = [(x0, y0, z), (x1, y0, z), (x1, y1, z), (x0, y1, z)]
        mesh = b.mesh(corners[:3], [b.WHITE] * 3) if draw(st.booleans()) else b.quad_mesh(corners, b.WHITE)
        op = st.sampled_from(STENCIL_OPS)
        st_state = Stencil(test=True, func=draw(st.sampled_from(("always",) + COMPARE_FUNCS)),
                           ref=draw(_byte()), read_mask=draw(_byte(0x0F, 0xF0, 0x3C)),
                           write_mask=draw(_byte(0x0F, 0xF0, 0x81)), sfail=draw(op), dpfail=draw(op), dppass=draw(op))
        draws.append(b.make_draw(mesh, depth_test=draw(st.booleans()), stencil=st_state))
    return stencil_scene(size, draws, "stencil.ops", clear_stencil=draw(_byte(1, 128, 254)))


def _byte(*between):
    """A stencil value, mask or reference: the ends 255 and 0 (where saturation, wrapping and an
    empty mask act) as often as a value between; shrinks to 255."""
    return st.one_of(st.sampled_from((255, 0)), st.sampled_from(between) if between else st.nothing(),
                     st.integers(0, 255))
