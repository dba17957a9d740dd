"""helitow.frames: the cross product of two 3-vectors that IS2 takes for every flight."""

import numpy as np
from helitow.frames import cross3


def test_cross3_is_numpys_cross_to_the_bit_and_a_cross_product():
    rng = np.random.default_rng(7)
    for scale in (1e-300, 1e-8, 1.0, 3.7e4, 1e150):
        for _ in range(500):
            a, b = rng.normal(size=3) * scale, rng.normal(size=3) * scale
            c = cross3(a, b)
            assert c.dtype == np.float64 and c.shape == (3,)
            np.testing.assert_array_equal(c, np.cross(a, b))
            np.testing.assert_array_equal(cross3(b, a), -c)  # antisymmetric, exactly
    # the laws: orthogonal to both factors, |a × b| = |a||b| sin(angle), e_x × e_y = e_z
    a, b = np.array([1.0, 2.0, -0.5]), np.array([-3.0, 0.25, 4.0])
    c = cross3(a, b)
    assert abs(c @ a) < 1e-13 and abs(c @ b) < 1e-13
    cos = a @ b / (np.linalg.norm(a) * np.linalg.norm(b))
    assert np.isclose(np.linalg.norm(c), np.linalg.norm(a) * np.linalg.norm(b)
                      * np.sqrt(1 - cos ** 2))
    np.testing.assert_array_equal(cross3([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]), [0.0, 0.0, 1.0])
