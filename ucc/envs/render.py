"""rgb_array frames of a cart-pole drawn with numpy (gymnasium's geometry, no pygame)."""
from __future__ import annotations

import numpy as np

WIDTH, HEIGHT = 600, 400
CART_W, CART_H, POLE_W = 50.0, 30.0, 10.0
CART_Y = 100.0                       # the cart's centre, pixels above the bottom
TRACK = (0, 0, 0)
CART = (0, 0, 0)
POLE = (202, 152, 101)
AXLE = (129, 132, 203)


def cartpole_frame(x: float, theta: float, x_threshold: float = 2.4,
                   pole_half_length: float = 0.5) -> np.ndarray:
    """A (400, 600, 3) uint8 frame: track, cart at ``x`` m, pole at ``theta`` rad."""
    img = np.full((HEIGHT, WIDTH, 3), 255, dtype=np.uint8)
    scale = WIDTH / (2 * x_threshold)
    pole_len = scale * 2 * pole_half_length
    cx = x * scale + WIDTH / 2.0
    # work in y-up coordinates, flip at the end (row = HEIGHT - 1 - y)
    ys, xs = np.mgrid[0:HEIGHT, 0:WIDTH]
    ys = HEIGHT - 1 - ys
    img[HEIGHT - 1 - int(CART_Y - CART_H / 2), :] = TRACK
    cart = (np.abs(xs - cx) <= CART_W / 2) & (np.abs(ys - CART_Y) <= CART_H / 2)
    img[cart] = CART
    ax, ay = cx, CART_Y + CART_H / 4            # the axle
    dx, dy = np.sin(theta), np.cos(theta)       # the pole's direction (theta from vertical)
    t = np.clip((xs - ax) * dx + (ys - ay) * dy, 0.0, pole_len)
    dist2 = (xs - ax - t * dx) ** 2 + (ys - ay - t * dy) ** 2
    img[dist2 <= (POLE_W / 2) ** 2] = POLE
    img[(xs - ax) ** 2 + (ys - ay) ** 2 <= (POLE_W / 2) ** 2] = AXLE
    return img
