"""Issue 17's warp decoder: the resampling, its edge rules, and that it learns through the field."""
import math

import numpy as np
import pytest
import torch

from src.errors import InputError
from src.learning.model import ModelConfig, PredictiveModel, warp_image
from src.world.camera import render
from src.world.rooms import make_room


def warp_model(**kw):
    torch.manual_seed(0)
    return PredictiveModel(ModelConfig(state_dim=8, decoder="warp", **kw))


def test_a_pure_roll_of_the_panoramic_image_is_reproduced_exactly():
    room = make_room("wall", texture=5)
    pose = np.array([[70.0, 130.0, 0.3]])
    step = 2 * math.pi / 256
    for k in (1, 7, -40, 64):
        before = torch.as_tensor(render(room, pose, fov=2 * math.pi))
        turned = pose + [[0.0, 0.0, k * step]]
        after = torch.as_tensor(render(room, turned, fov=2 * math.pi))
        assert torch.equal(torch.roll(before, k, -1), after), "turning by k pixels' angle rolls the image"
        field = torch.full((1, 256), -float(k))
        assert torch.equal(warp_image(before, field, circular=True), after)
    img = torch.rand(3, 3, 256)
    for k in (3, 100, 255):
        assert torch.equal(warp_image(img, torch.full((3, 256), -float(k)), True), torch.roll(img, k, -1))
        assert torch.equal(warp_image(img, torch.full((3, 256), float(k)), True), torch.roll(img, -k, -1))


def test_linear_interpolation_and_the_edge_rules():
    img = torch.arange(256.0).repeat(2, 3, 1)  # (2, 3, 256): pixel i holds i
    half = warp_image(img, torch.full((2, 256), 0.5), circular=False)
    assert torch.allclose(half[..., :-1], img[..., :-1] + 0.5) and torch.all(half[..., -1] == 255)
    assert torch.all(warp_image(img, torch.full((2, 256), 300.0), circular=False) == 255), "clamped to the last pixel"
    assert torch.all(warp_image(img, torch.full((2, 256), -300.0), circular=False) == 0)
    wrapped = warp_image(img, torch.full((2, 256), 0.5), circular=True)
    assert torch.isclose(wrapped[0, 0, -1], torch.tensor(127.5)), "pixel 255 blends with pixel 0 when circular"
    assert torch.equal(warp_image(img, torch.full((2, 256), 256.0), circular=True), img)


def test_a_zero_field_and_residual_return_the_last_image():
    img = torch.rand(4, 3, 256)
    for circular in (False, True):
        assert torch.equal(warp_image(img, torch.zeros(4, 256), circular), img)
    model = warp_model()
    last = model.decoder.trunk.deconv[-1]
    with torch.no_grad():
        last.weight.zero_()
        last.bias.zero_()
    field, residual, warped = model.warp_parts(torch.randn(4, 8), img)
    assert torch.all(field == 0) and torch.all(residual == 0)
    assert torch.equal(model.decode(torch.randn(4, 8), img), img)


def test_gradients_reach_the_field():
    model = warp_model(warp_range=16.0)
    frames = torch.rand(3, 14, 3, 256)
    target = torch.roll(frames[:, -1], 2, -1)
    pred, _ = model(frames, torch.rand(3, 14, 2))
    ((pred - target) ** 2).mean().backward()
    out_weight = model.decoder.trunk.deconv[-1].weight  # (in, 4, k): output map 0 is the field
    assert out_weight.grad[:, 0].abs().sum() > 0 and out_weight.grad[:, 1:].abs().sum() > 0
    assert model.encoder.conv[0].weight.grad.abs().sum() > 0 and model.lstm.weight_ih_l0.grad.abs().sum() > 0
    field, _, _ = model.warp_parts(100 * torch.randn(3, 8), frames[:, -1])
    assert field.abs().max() <= 16.0


def test_warp_options_are_checked_and_paint_stays_the_default():
    paint = PredictiveModel(ModelConfig())
    assert paint.n_parameters() == 18_302 and ModelConfig().decoder == "paint"
    assert not any("trunk" in k for k in paint.state_dict())
    torch.manual_seed(0)
    a = PredictiveModel(ModelConfig()).state_dict()
    torch.manual_seed(0)
    b = PredictiveModel(ModelConfig(warp_range=72.0, circular=True)).state_dict()  # warp fields unused by paint
    assert all(torch.equal(a[k], b[k]) for k in a)
    for bad, message in ((dict(decoder="spray"), "unknown decoder"), (dict(decoder="warp", skip=True), "no skip"),
                         (dict(decoder="warp", target="delta"), "target 'next'"),
                         (dict(decoder="warp", warp_range=0.0), "warp_range")):
        with pytest.raises(InputError, match=message):
            PredictiveModel(ModelConfig(**bad))
    with pytest.raises(InputError, match="warp decoder"):
        paint.warp_parts(torch.zeros(1, 3), torch.zeros(1, 3, 256))


@pytest.mark.slow
def test_warp_figure_shows_the_models_field_for_a_turn_a_move_and_a_stop():
    from src.figures.canvas import COLUMN_WIDTH
    from src.figures.warp import CASES, warp_cases, warp_figure
    from src.learning.config import TrainConfig
    from src.learning.step import evaluate, tensors
    from src.world.moves import kinds
    from src.world.trajectory import collect

    traj = collect("invisible_wall", 1500, 0)
    cases = warp_cases(traj)
    assert list(cases) == list(CASES)
    assert [kinds(traj, [s + 13])[0] for s in cases.values()] == ["turn", "free", "stop"]
    model = warp_model()
    fig = warp_figure(model, traj, TrainConfig(state_dim=8))
    assert fig.get_size_inches()[0] <= COLUMN_WIDTH
    s = np.array(list(cases.values()))
    obs, act = tensors(traj)
    _, _, z, _ = evaluate(model, obs, act, s, 15)
    with torch.no_grad():
        field = model.warp_parts(torch.as_tensor(z), obs[torch.as_tensor(s + 13)])[0].numpy()
    lines = [ax.lines[-1].get_ydata() for ax in fig.axes if ax.lines]
    assert len(lines) == 3 and all(np.allclose(y, f) for y, f in zip(lines, field))
    with pytest.raises(InputError, match="warp decoder"):
        warp_figure(PredictiveModel(ModelConfig()), traj, TrainConfig())


@pytest.mark.parametrize("decoder, target", [("paint", "next"), ("paint", "delta"), ("warp", "next")])
def test_every_decoder_pickles_and_predicts_the_same_after(decoder, target):
    """A worker process sends its trained model back to the parent by pickling it (the
    investigation's pool): every body must pickle, and predict the same once unpickled."""
    import pickle

    model = PredictiveModel(ModelConfig(decoder=decoder, target=target, state_dim=16)).eval()
    images, actions = torch.rand(2, 15, 3, 256), torch.rand(2, 15, 2)
    copy = pickle.loads(pickle.dumps(model))
    with torch.no_grad():
        torch.testing.assert_close(copy(images, actions), model(images, actions))
