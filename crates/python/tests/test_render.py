"""rgb_array frames from the offscreen renderer."""
import numpy as np
import pytest

import skillchain


def test_rgb_array_frames_show_the_scene_and_follow_the_state():
    env = skillchain.make("stack", stage="reach", render_mode="rgb_array", width=160, height=120)
    env.reset(seed=0)
    try:
        first = env.render()
    except RuntimeError as e:
        pytest.skip(f"no offscreen OpenGL here: {e}")
    assert first.shape == (120, 160, 3) and first.dtype == np.uint8
    assert first.std() > 10, "a frame of one colour is not the scene"
    env.reset(seed=1)
    assert not np.array_equal(first, env.render()), "another start (other cube positions) must look different"
    assert skillchain.make("stack", stage="reach").render() is None
