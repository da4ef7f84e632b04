"""Rendering of the robot: exact outline, ball with a spin mark coloured by contact mode,
torque indicator and a short trail, as ``uint8`` RGB arrays (Pillow)."""

from __future__ import annotations

from collections import deque

import numpy as np

from butterfly_gym._native import Simulator

#: Ball colour per contact mode.
MODE_COLOURS = {"stick": (40, 160, 60), "slip": (230, 140, 20), "flight": (200, 40, 40)}
#: Half-width of the drawn scene [m].
VIEW = 0.2


class Renderer:
    """Draws frames of a simulator state; keeps the trail of the ball centre."""

    def __init__(self, width: int = 480, height: int = 480, trail: int = 40) -> None:
        try:
            from PIL import Image, ImageDraw  # noqa: F401  (checked here, used in frame)
        except ImportError as err:  # pragma: no cover - pillow is a dependency
            from gymnasium.error import DependencyNotInstalled

            raise DependencyNotInstalled('rendering needs Pillow: pip install "pillow"') from err
        self.width, self.height = width, height
        self.trail: deque[tuple[float, float]] = deque(maxlen=trail)
        self._outline: np.ndarray | None = None

    def clear(self) -> None:
        """Forgets the trail (at reset)."""
        self.trail.clear()

    def record(self, q: np.ndarray) -> None:
        """Adds the ball centre of state ``q`` to the trail (called every step)."""
        beta = q[2] - q[0]
        self.trail.append((float(q[1] * np.sin(beta)), float(q[1] * np.cos(beta))))

    def _to_pixels(self, points: np.ndarray) -> list[tuple[float, float]]:
        scale = min(self.width, self.height) / (2 * VIEW)
        x = self.width / 2 + points[:, 0] * scale
        y = self.height / 2 - points[:, 1] * scale
        return list(zip(x.tolist(), y.tolist()))

    def frame(self, sim: Simulator, torque_fraction: float) -> np.ndarray:
        """An RGB frame (height x width x 3, uint8) of the simulator's current state."""
        from PIL import Image, ImageDraw

        if self._outline is None:
            phi = np.linspace(0.0, 2 * np.pi, 721)
            self._outline = np.array([sim.plate.point(p) for p in phi])
        q, _ = sim.state()
        theta, rc, varphi, psi = q
        rot = np.array([[np.cos(theta), -np.sin(theta)], [np.sin(theta), np.cos(theta)]])
        outline = self._outline @ rot.T
        beta = varphi - theta
        centre = np.array([rc * np.sin(beta), rc * np.cos(beta)])
        image = Image.new("RGB", (self.width, self.height), (250, 250, 245))
        draw = ImageDraw.Draw(image)
        draw.polygon(self._to_pixels(outline), fill=(170, 185, 205), outline=(60, 70, 90))
        draw.ellipse([self.width / 2 - 4, self.height / 2 - 4, self.width / 2 + 4, self.height / 2 + 4], fill=(60, 70, 90))
        if len(self.trail) > 1:
            draw.line(self._to_pixels(np.array(self.trail)), fill=(120, 120, 200), width=2)
        radius = sim.params.effective_radius
        scale = min(self.width, self.height) / (2 * VIEW)
        (cx, cy), = self._to_pixels(centre[None, :])
        r_px = radius * scale
        draw.ellipse([cx - r_px, cy - r_px, cx + r_px, cy + r_px], fill=MODE_COLOURS[sim.mode], outline=(20, 20, 20))
        spin = theta + psi  # absolute ball angle, counter-clockwise
        mark = centre + 0.9 * radius * np.array([-np.sin(spin), np.cos(spin)])
        (mx, my), = self._to_pixels(mark[None, :])
        draw.line([(cx, cy), (mx, my)], fill=(250, 250, 250), width=3)
        bar = torque_fraction * (self.width / 2 - 20)
        left, right = sorted((self.width / 2, self.width / 2 + bar))
        draw.rectangle([left, self.height - 18, right, self.height - 8], fill=(90, 90, 90))
        draw.line([(self.width / 2, self.height - 22), (self.width / 2, self.height - 4)], fill=(0, 0, 0))
        return np.asarray(image, dtype=np.uint8)


class HumanWindow:
    """A pygame window showing frames at the env's rate."""

    def __init__(self, width: int, height: int, fps: float) -> None:
        try:
            import pygame
        except ImportError as err:
            from gymnasium.error import DependencyNotInstalled

            raise DependencyNotInstalled('render_mode="human" needs pygame: pip install "butterfly-gym[render]"') from err
        self._pygame = pygame
        # the display alone: pygame.init() would also start audio, which a window does not need
        pygame.display.init()
        self.screen = pygame.display.set_mode((width, height))
        pygame.display.set_caption("ButterflyRoll")
        self.clock = pygame.time.Clock()
        self.fps = fps

    def show(self, frame: np.ndarray) -> None:
        """Shows one frame and waits to keep the frame rate."""
        pg = self._pygame
        pg.event.pump()
        self.screen.blit(pg.surfarray.make_surface(frame.swapaxes(0, 1)), (0, 0))
        pg.display.flip()
        self.clock.tick(self.fps)

    def close(self) -> None:
        """Closes the window."""
        self._pygame.display.quit()
