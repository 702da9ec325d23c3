"""The constant-gain Kalman filters of eqs 87-92 (numpy only).

    nu_k    = y_k - C X^_k - D_u u_k-1                     (87, over the valid channels)
    X-_k    = X^_k + F nu_k                                (90, 91; the bias part is 92)
    X^_k+1  = Phi X-_k + Gamma u_k + Psi eta-_k            (88, 89)

X = (x, W, b): the aircraft state, the wind generator state, the sensor biases. The
bias rows of Phi are the identity, so X^_k+1's bias part is b^_k + F_b nu_k (eq 92).

A channel whose measurement is missing (NaN, a validity flag false, or not in the
current gain set) gets nu = 0: the filter coasts on its prediction for that channel.
So does a channel the filter's innovation gate rejects (innovation_gate.py).

The products are `ndarray.dot`, not `@`: for a matrix and a vector both make the same BLAS
gemv call (the same bits), but `@` goes through the matmul ufunc's dispatch first, which
costs 0.5 to 0.8 us more a call than these 6- to 35-column products themselves (measured
on this machine, numpy 2.4; the autopilot's step makes about 20 of them).

Each product's vector is packed from Python floats (struct, native doubles: the same bits), not
np.concatenate'd: 7.5 k instructions against 14.9 k for a 30-entry vector of a state array and
two lists (callgrind, numpy 2.4, with pack and np.frombuffer). It is packed in place
(Struct.pack_into) into an array the filter keeps per length, read only by the product after
it: that saves a bytes object and an np.frombuffer array, about 0.6 k instructions a product. The filter keeps the float lists
(tolist) of the last prediction and estimate it made, each with its array (`floats`): the
product after it, the next step's update and the autopilot's state memo read them instead of
converting the state again. That holds because nothing changes a filter state in place (the
autopilot's memo relies on it too; tests/test_filter_fusion.py checks it along a landing).
"""

from __future__ import annotations

import struct

import numpy as np

from .innovation_gate import innovation_sd


class _PackersInto(dict):
    """n -> the pack_into function of n native doubles (struct.Struct, made on first use). A
    module table, not the filter's attribute: the FMU state codec saves data, not functions."""

    def __missing__(self, n: int):
        pack_into = self[n] = struct.Struct(f"{n}d").pack_into
        return pack_into


_PACK_INTO = _PackersInto()


class AxisFilter:
    def __init__(self, f: dict):
        self.states = tuple(f["states"])
        self.meas = tuple(f["meas"])
        self.n_x, self.n_w = int(f["n_x"]), int(f["n_w"])
        self.Phi = np.asarray(f["Phi"], float)
        self.Gamma = np.asarray(f["Gamma"], float)
        self.Psi = np.asarray(f["Psi"], float)
        self.C = np.asarray(f["C"], float)
        self.Du = np.asarray(f["Du"], float)
        self.sigma = np.asarray(f["sigma"], float)
        self.Phi_h = np.asarray(f["Phi_half"], float)
        self.Gamma_h = np.asarray(f["Gamma_half"], float)
        self.Psi_h = np.asarray(f["Psi_half"], float)
        self.Gamma_early = self.Phi_h @ self.Gamma_h   # input held over the first half sample
        # the time updates as one product each, [Phi | Gamma | Psi] [X; u; eta]: a numpy call
        # costs more than these 15- to 20-row products, and four products and three sums
        # are seven calls (the sum's rounding differs from the separate products' by ulps)
        self._step_matrix = np.hstack([self.Phi, self.Gamma, self.Psi])
        self._step_matrix_held = np.hstack([self.Phi, self.Gamma_early, self.Gamma_h, self.Psi])
        self._half_matrix = np.hstack([self.Phi_h, self.Gamma_h, self.Psi_h])
        self._meas_matrix = np.hstack([self.C, self.Du])           # [C | D_u] [X; u_prev]
        self.gains = {name: np.asarray(gs["F"], float) for name, gs in f["gains"].items()}
        self.used = {name: np.array([m in gs["meas_used"] for m in self.meas]) for name, gs in f["gains"].items()}
        self._used_lists = {name: used.tolist() for name, used in self.used.items()}
        # the usual update (every channel valid, none rejected by the gate) as one product
        # per gain set, [nu; X-] = [-C | -D_u | I; I - F C | -F D_u | F] [X; u_prev; y], F's
        # columns of the channels the set leaves out zeroed (their nu is 0); it rounds
        # differently from nu first and X + F nu after, by ulps (tests/test_filter_fusion.py)
        m, n = len(self.meas), len(self.states)
        self._update_matrix = {}
        for name, F in self.gains.items():
            Fu = F * self.used[name]
            self._update_matrix[name] = np.vstack([np.hstack([-self.C, -self.Du, np.eye(m)]),
                                                   np.hstack([np.eye(n) - Fu @ self.C, -Fu @ self.Du, Fu])])
        self._unused = {name: [i for i, u in enumerate(used) if not u] for name, used in self._used_lists.items()}
        self.X = np.zeros(n)       # X^_k: the prediction for the current sample
        self.Xbar = np.zeros(n)    # X-_k: the filtered estimate
        self._nu = [0.0] * m       # the last update's innovations (the property nu)
        # (array, its tolist) of the last prediction and estimate made here (`floats`)
        self._x_floats = self._xbar_floats = (None, None)
        # the products' vector lengths: [X; u_prev; y], [X; u; eta], [X; u_early; u; eta]
        k, e = self.Gamma.shape[1], self.Psi.shape[1]
        self._n_update, self._n_step, self._n_held = n + k + m, n + k + e, n + 2 * k + e
        # the products' vectors, packed in place (struct pack_into: the same bits as a pack
        # and np.frombuffer, without a new bytes object and array a product); each is read
        # only by the one product after its packing, so one per length and filter will do
        self._vec = {j: np.zeros(j) for j in (self._n_update, self._n_step, self._n_held)}
        self.index = {s: i for i, s in enumerate(self.states)}
        self.gate = None           # an InnovationGate, set by its owner

    @property
    def x(self) -> np.ndarray:
        return self.X[:self.n_x]

    @property
    def w(self) -> np.ndarray:
        return self.X[self.n_x:self.n_x + self.n_w]

    @property
    def nu(self) -> np.ndarray:
        """The innovations of the last update (a copy)."""
        return np.array(self._nu)

    @nu.setter
    def nu(self, value) -> None:
        self._nu = np.asarray(value, float).tolist()

    def floats(self, X: np.ndarray) -> list:
        """X.tolist(), without a new conversion if X is the last prediction or estimate this
        filter made (a state array is never changed in place)."""
        a, xs = self._x_floats
        if a is X:
            return xs
        a, xs = self._xbar_floats
        if a is X:
            return xs
        return X.tolist()

    def innovation_sd(self) -> dict[str, np.ndarray]:
        """sqrt(S_ii) of the steady-state innovation of each gain set."""
        return {name: innovation_sd(self.C, F, self.sigma, self.used[name]) for name, F in self.gains.items()}

    def predicted_measurement(self, u_prev) -> np.ndarray:
        return self.C.dot(self.X) + self.Du.dot(u_prev)

    def update(self, y, valid, u_prev: np.ndarray, gain_set: str) -> np.ndarray:
        """Measurement update (eqs 87, 90-92); returns the filtered estimate X-_k. y: the
        measurements (an array or a list of floats); valid: one bool per channel (a list or an
        array)."""
        used = self._used_lists[gain_set]
        if type(valid) is list and all(valid):
            # every channel valid (the usual step): nu and X- out of one product, X- kept
            # unless the gate rejects a channel; nu and X-'s floats from one tolist
            m = len(used)
            X, (a, xs) = self.X, self._x_floats     # (floats(X) without the call when X is it)
            if a is not X:
                xs = self.floats(X)
            v = self._vec[self._n_update]
            _PACK_INTO[self._n_update](v, 0, *xs, *u_prev, *y)
            r = self._update_matrix[gain_set].dot(v)
            rl = r.tolist()
            nu = rl[:m]
            mask = used if self.gate is None else self.gate.screen(nu, used, gain_set)
            for i in self._unused[gain_set]:
                nu[i] = 0.0
            self._nu = nu
            if mask is used or mask == used:    # (the gate's steady case returns `used` itself)
                self.Xbar = Xbar = r[m:]
                self._xbar_floats = (Xbar, rl[m:])
                return Xbar
            for i, k in enumerate(mask):        # (rejected by the gate: X + F nu below)
                if not k:
                    nu[i] = 0.0
            nu = np.array(nu)
        else:
            nu = y - self._meas_matrix.dot(np.concatenate((self.X, u_prev)))
            # the mask and the zeroing on Python lists: 6 to 10 channels, where numpy's per-call
            # cost is more than the work (the list's selection is np.where's, value for value)
            mask = [bool(a) and b for a, b in zip(valid.tolist() if hasattr(valid, "tolist") else valid, used)]
            if self.gate is not None:
                mask = self.gate.screen(nu.tolist(), mask, gain_set)
                if not all(mask):
                    for i, k in enumerate(mask):    # (nu is this call's own array: zeroed in place)
                        if not k:
                            nu[i] = 0.0
            elif not all(mask):
                nu = np.where(mask, nu, 0.0)
            self._nu = nu.tolist()
        self.Xbar = self.X + self.gains[gain_set].dot(nu)
        return self.Xbar

    def predict(self, u: np.ndarray, eta, u_early: np.ndarray | None = None) -> np.ndarray:
        """Time update (eqs 88-89) over one sample, eta held (u, u_early and eta: arrays or lists
        of floats); the command u applied over the sample, or u_early over its first half and u
        over the second."""
        Xbar, (a, xs) = self.Xbar, self._xbar_floats    # (floats(Xbar) without the call when Xbar is it)
        if a is not Xbar:
            xs = self.floats(Xbar)
        if u_early is None:
            v = self._vec[self._n_step]
            _PACK_INTO[self._n_step](v, 0, *xs, *u, *eta)
            X = self._step_matrix.dot(v)
        else:
            v = self._vec[self._n_held]
            _PACK_INTO[self._n_held](v, 0, *xs, *u_early, *u, *eta)
            X = self._step_matrix_held.dot(v)
        self.X = X
        self._x_floats = (X, X.tolist())       # (the step's memo and the next update read them)
        return X

    def advance_half(self, X: np.ndarray, u: np.ndarray, eta) -> np.ndarray:
        """The state half a sample after X with u and eta (as in predict) held."""
        a, xs = self._x_floats              # (floats(X) without the call when X is the prediction)
        if a is not X:
            xs = self.floats(X)
        v = self._vec[self._n_step]
        _PACK_INTO[self._n_step](v, 0, *xs, *u, *eta)
        return self._half_matrix.dot(v)
