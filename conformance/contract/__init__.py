"""The contract: plain data every renderer and the judge share, and nothing else of the project.

    scene.py        the Scene (what every renderer draws), its JSON form and its validation
    texture.py      the Scene's textures, samplers and texture stages (validated with it)
    fragment.py     a draw's fog, alpha test, blending and stencil; a pass's accumulation ops
    advanced.py     bump maps, environment maps, the lecture's program, levels of detail
    validation.py   the field checks and SceneError every module above validates through
    precision.py    Precision: what a backend declares about its own arithmetic
    expectation.py  Expectation: the reference's answer for a scene (ideal, candidates, tolerance)
    frame.py        Frame: a backend's answer for a scene (the buffers it read back)
    geometry.py     matrix constructors for building scenes (renderers never call them)

The reference fills Expectations, a backend returns Frames, the judge compares the two; none of
them sees the others. The modules here import numpy and each other only (docs/architecture.md);
validation.py imports none of them, so none of them has to be imported first.
`conformance.scene` and `conformance.precision` re-export scene.py and precision.py under the
paths the backend protocol documents.
"""
