"""`Controller`: the one interface the fixed-step loop calls (state in, joint torque out)."""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from cdrr_pin._types import FloatArray
from cdrr_pin.control._params import FrozenArrays, to_json


class Controller(FrozenArrays, ABC):
    """A joint-space tracking controller.

    The loop calls :meth:`torque` once per time step with the measured state and the reference.
    Any internal state (e.g. the boundary layer of the independent-joint compensation) lives in
    the controller; :meth:`reset` restores it to its initial value, so one controller object can
    be reused for several runs with bit-identical results.

    Errors are e = q − q_d and ė = q̇ − q̇_d (Eq. 28). Gains are diagonal (a scalar or one
    value per joint).
    """

    #: Short identifier used in records and by :func:`~cdrr_pin.control.make_controller`.
    name: str

    def reset(self) -> None:
        """Restore the initial internal state (boundary layer β(0), any memory).

        A controller without internal state (PD + gravity, computed torque, the Lyapunov law,
        impedance, transparency) keeps this default, which does nothing.
        """

    @abstractmethod
    def torque(
        self,
        t: float,
        q: FloatArray,
        v: FloatArray,
        q_d: FloatArray,
        v_d: FloatArray,
        a_d: FloatArray,
    ) -> FloatArray:
        """Joint torque command.

        The hot path of the simulation: the arguments are *not* validated here (the loop has
        already checked them).

        Args:
            t: Time [s].
            q: Measured joint angles (n,) [rad].
            v: Measured joint rates (n,) [rad/s].
            q_d: Desired joint angles (n,) [rad].
            v_d: Desired joint rates (n,) [rad/s].
            a_d: Desired joint accelerations (n,) [rad/s²].

        Returns:
            Joint torque (n,) [N·m], a new array (not a view of any internal buffer).
        """

    def observe(self, tensions: FloatArray, a_mat: FloatArray) -> None:
        """Receive the measured cable tensions before the next :meth:`torque` (optional).

        The loop calls it at every control step after the first, just before :meth:`torque`,
        with the tensions *measured* (the rigid plant: those applied over the previous step,
        F + Ω; an elastic plant: its tension sensors' readings) and the structure matrix at
        the measured configuration. A controller that estimates the interaction torque (an
        admittance controller) overrides it; the loop calls it only for those, so the others
        cost nothing. The arrays belong to the loop: copy what you keep.

        Args:
            tensions: Measured tensions (m,) [N].
            a_mat: A(q) at the measured q (n, m) [N·m/N].
        """

    @abstractmethod
    def params(self) -> dict[str, object]:
        """The controller's parameters, JSON-serialisable, for records (includes ``name``)."""

    def _named(self, **values: object) -> dict[str, object]:
        """``{"name": self.name, **values}`` with every array as a float (0-d) or a list of
        floats: the JSON-serialisable record that :meth:`params` returns."""
        out: dict[str, object] = {"name": self.name}
        for key, value in values.items():
            out[key] = to_json(value) if isinstance(value, np.ndarray) else value
        return out

    def __repr__(self) -> str:
        inner = ", ".join(f"{k}={v!r}" for k, v in self.params().items() if k != "name")
        return f"{type(self).__name__}({inner})"
