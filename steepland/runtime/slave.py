"""The steepland FMU layer: the Python side of the pythonfmu export library.

pythonfmu's binary calls a fixed set of methods on the slave object (do_step,
get_real, set_real, _get_fmu_state, ... and _get_log_queue); this class provides
them with what pythonfmu's own Fmi2Slave lacks:

* a complete modelDescription.xml: units with UnitDefinitions, descriptions,
  bounds, explicit variability, ModelStructure with honest dependencies,
  DefaultExperiment and the fixed communication step;
* refused inputs and parameters become fmi2Error with a message naming the
  variable and the value (through the steepland shim, see steepland/fmi/shim.c),
  never a crash and never silence;
* FMU state that covers the whole instance (numpy arrays, integrators, random
  generators), not just the registered variables, serialised in a data-only format
  (state_codec.py: never pickle, since the bytes come from the host);
* every exception of a protocol method is caught here and logged with status
  error, naming the call: pythonfmu's own exception path (fmi2Fatal) leaves the
  instance half freed, so it must never run (the shim turns an error-status
  message into the call's fmi2Error);
* one get or set call costs one attrgetter, however many values it moves; the
  per-step input range check is one C-level comparison pass (the named refusal is
  worked out only when a value fails it).

The module imports only the standard library, so it can be vendored into every
FMU under a name of its own.
"""

from __future__ import annotations

import copy
import math
import operator
from dataclasses import dataclass, field
from xml.etree.ElementTree import Element, SubElement

from . import state_codec
from .errors import ModelInputError

# A Boolean the shim reads after fmi2DeSerializeFMUstate: True means "the state was refused"
# (the refusal is logged by that read). Not in the model description: hosts get fmi2Error.
ERROR_VR = 2147483647
# A String the shim sets when it reuses a freed instance's pythonfmu half for a new instance.
INSTANCE_NAME_VR = 2147483646
# A String the shim sets to ask for the layer's direct calls: the next fmi2GetFMUstate then
# returns them (_direct_calls) instead of a state, and the shim calls them while stepping
# without pythonfmu's per-call marshalling (steepland/fmi/shim.c, "direct calls").
DIRECT_VR = 2147483645
# The layer's description of the FMU for the shim (written by the builder into resources/).
LAYER_FILE = "steepland_layer.txt"

_STATUS = {"ok": 0, "warning": 1, "discard": 2, "error": 3, "fatal": 4}
# bound for inputs declared without min/max: `lo <= v <= hi` then rejects NaN and +-inf too
_FLOAT_MAX = 1.7976931348623157e308
_le = operator.le

_CATEGORY = {0: "logAll", 1: "logStatusWarning", 2: "logStatusDiscard", 3: "logStatusError",
             4: "logStatusFatal"}

# SI units and their base-unit exponents (FMI 2.0 section 2.2.2).
UNITS: dict[str, dict[str, int]] = {
    "1": {},
    "s": {"s": 1},
    "1/s": {"s": -1},
    "m": {"m": 1},
    "m2": {"m": 2},
    "m/s": {"m": 1, "s": -1},
    "m/s2": {"m": 1, "s": -2},
    "rad": {"rad": 1},
    "rad/s": {"rad": 1, "s": -1},
    "rad/s2": {"rad": 1, "s": -2},
    "kg": {"kg": 1},
    "kg.m2": {"kg": 1, "m": 2},
    "kg/m3": {"kg": 1, "m": -3},
    "N": {"kg": 1, "m": 1, "s": -2},
    "N/s": {"kg": 1, "m": 1, "s": -3},
    "N.m": {"kg": 1, "m": 2, "s": -2},
    "Pa": {"kg": 1, "m": -1, "s": -2},
    "m2/s": {"m": 2, "s": -1},
    "m2/s2": {"m": 2, "s": -2},
}
_DISPLAY = {"rad": ("deg", 180.0 / math.pi), "rad/s": ("deg/s", 180.0 / math.pi),
            "m/s": ("kt", 3600.0 / 1852.0), "m": ("ft", 1.0 / 0.3048)}


@dataclass
class Variable:
    name: str
    kind: str  # Real, Integer, Boolean, String
    causality: str
    variability: str
    description: str
    unit: str | None = None
    start: object = None
    initial: str | None = None
    min: float | None = None
    max: float | None = None
    depends_on: tuple[str, ...] | None = ()
    init_depends_on: tuple[str, ...] | None = None
    vr: int = -1
    extra: dict = field(default_factory=dict)


class LogMessage:
    """What pythonfmu's binary reads off the log queue (status, category, msg)."""

    __slots__ = ("status", "category", "msg")

    def __init__(self, status: int, category: str, msg: str):
        self.status = status
        self.category = category
        self.msg = msg


class _RefusedState:
    """What the layer hands pythonfmu instead of a state it could not make or read."""

    __slots__ = ("reason",)

    def __init__(self, reason: str):
        self.reason = reason


def read_layer(resources: str | None) -> dict[str, str]:
    """The `key value` lines of the layer file in an FMU's resources (empty outside an FMU)."""
    if not resources:
        return {}
    try:
        with open(f"{resources}/{LAYER_FILE}", encoding="utf-8") as fh:
            return dict(line.rstrip("\n").partition(" ")[::2] for line in fh if " " in line)
    except OSError:
        return {}


class Fmi2Slave:
    """Base of every steepland FMU.

    The name matters: pythonfmu's binary picks the class of the entry module
    whose method resolution order holds a class named ``Fmi2Slave``.

    A subclass sets the class attributes below, declares its variables in
    ``__init__`` with :meth:`real`, :meth:`integer`, :meth:`boolean` and
    implements :meth:`initialize` and :meth:`step`. Variables are attributes of
    the instance under their FMI names.
    """

    model_identifier: str = ""
    description: str = ""
    step_size: float = 0.05
    stop_time: float = 60.0
    version: str = "0.1.0"
    author: str = "steepland"
    license: str = "MIT"
    #: attributes that are configuration, not state; left out of FMU states
    state_exclude: frozenset = frozenset()

    _LAYER_ATTRS = frozenset({"_vars", "_by_name", "_getters", "log_queue", "_inputs",
                              "_input_bounds", "_setters", "_set_names",
                              "instance_name", "resources", "visible", "_logger_id", "_guid"})

    def __init__(self, **kwargs):
        self.instance_name = kwargs.get("instance_name", "steepland")
        self.resources = kwargs.get("resources")
        self.visible = kwargs.get("visible", False)
        self._logger_id = kwargs.get("logger")
        self.log_queue: list[LogMessage] = []
        self._vars: list[Variable] = []
        self._by_name: dict[str, Variable] = {}
        self._getters: dict[tuple, operator.attrgetter] = {}
        self._inputs: list[tuple[str, float | None, float | None, str]] = []
        # caches derived from the declarations (built on first use, reset by _add)
        self._input_bounds: tuple | None = None  # (getter, lows, highs) of the Real inputs
        self._setters: list[str | None] | None = None  # per vr: name if a plain input, else None
        self._set_names: dict[tuple, tuple | None] = {}  # vrs -> their names if all plain inputs
        self._initialized = False
        self._in_init = False
        self._stale = False
        self._pending_error: str | None = None

    @property
    def variables(self) -> tuple[Variable, ...]:
        """The declared variables, in value-reference order."""
        return tuple(self._vars)

    @property
    def pending_error(self) -> str | None:
        """What a refused call (a parameter set, exitInitializationMode) left for the next
        doStep to report; None if nothing was refused."""
        return self._pending_error

    # ---- declaration -----------------------------------------------------

    def _add(self, var: Variable) -> Variable:
        if var.name in self._by_name:
            raise ValueError(f"{self.model_identifier}: variable {var.name} declared twice")
        if not var.name.isidentifier():
            raise ValueError(f"{self.model_identifier}: variable name {var.name!r} is not an identifier")
        if not var.description:
            raise ValueError(f"{self.model_identifier}: variable {var.name} has no description")
        var.vr = len(self._vars)
        self._vars.append(var)
        self._input_bounds = self._setters = None
        self._set_names = {}
        self._by_name[var.name] = var
        if var.start is not None and not hasattr(self, var.name):
            setattr(self, var.name, var.start)
        if var.causality == "input" and var.kind == "Real":
            self._inputs.append((var.name, var.min, var.max, var.unit or ""))
        return var

    def real(self, name: str, causality: str, unit: str, description: str, start: float | None = None,
             *, variability: str | None = None, initial: str | None = None, min: float | None = None,
             max: float | None = None, depends_on=(), init_depends_on=None) -> Variable:
        if unit not in UNITS:
            raise ValueError(f"{self.model_identifier}: {name} has unit {unit!r}, not one of {sorted(UNITS)}")
        if variability is None:
            variability = "fixed" if causality == "parameter" else "continuous"
        if start is None and causality in ("parameter", "input"):
            raise ValueError(f"{self.model_identifier}: {causality} {name} needs a start value")
        if start is not None:
            start = float(start)
        elif not hasattr(self, name):
            setattr(self, name, 0.0)
        return self._add(Variable(name, "Real", causality, variability, description, unit, start,
                                  initial, min, max, tuple(depends_on) if depends_on is not None else None,
                                  init_depends_on))

    def integer(self, name: str, causality: str, description: str, start: int | None = None, *,
                variability: str | None = None, min: int | None = None, max: int | None = None,
                depends_on=(), init_depends_on=None) -> Variable:
        if variability is None:
            variability = "fixed" if causality == "parameter" else "discrete"
        if start is None and not hasattr(self, name):
            setattr(self, name, 0)
        return self._add(Variable(name, "Integer", causality, variability, description, None,
                                  None if start is None else int(start), None, min, max,
                                  depends_on, init_depends_on))

    def boolean(self, name: str, causality: str, description: str, start: bool | None = None, *,
                variability: str | None = None, depends_on=(), init_depends_on=None) -> Variable:
        if variability is None:
            variability = "fixed" if causality == "parameter" else "discrete"
        if start is None and not hasattr(self, name):
            setattr(self, name, False)
        return self._add(Variable(name, "Boolean", causality, variability, description, None,
                                  None if start is None else bool(start), None, None, None,
                                  depends_on, init_depends_on))

    # ---- model hooks -----------------------------------------------------

    def initialize(self) -> None:
        """Called at exit from initialization mode: parameters are set."""

    def step(self, t: float, dt: float) -> None:
        raise NotImplementedError

    # ---- logging ---------------------------------------------------------

    def log(self, msg: str, status: str = "ok", category: str | None = None) -> None:
        code = _STATUS[status]
        self.log_queue.append(LogMessage(code, category or _CATEGORY[code], msg))

    def _refuse(self, message: str) -> None:
        self.log(f"{self.model_identifier} ({self.instance_name}): {message}", "error")

    # ---- the protocol pythonfmu's binary speaks --------------------------

    def _get_log_queue(self):
        return self.log_queue

    def _internal_error(self, call: str, exc: BaseException) -> None:
        """An exception where the layer expected none: logged as an error of this call
        (the shim then returns fmi2Error and refuses every later call but freeInstance)."""
        tb = exc.__traceback__
        while tb is not None and tb.tb_next is not None:
            tb = tb.tb_next
        where = f" ({tb.tb_frame.f_code.co_filename.rsplit('/', 1)[-1]}:{tb.tb_lineno})" if tb else ""
        self._refuse(f"{call}: internal error {type(exc).__name__}: {exc}{where}")

    def setup_experiment(self, start_time, stop_time=None, tolerance=None):
        pass

    def enter_initialization_mode(self):
        self._initialized = False
        self._in_init = True
        self._stale = True

    def _outputs_in_initialization_mode(self) -> None:
        """FMI 2.0 lets a master read the initial unknowns in initialization mode (libcosim
        does, to propagate start values): compute them from the current parameters and
        inputs. initialize() must therefore be repeatable: the same parameters and
        inputs give the same state, random generators included."""
        self._stale = False
        try:
            self._check_parameters()
            self.initialize()
        except ModelInputError:
            pass  # reported with fmi2Error by exit_initialization_mode

    def exit_initialization_mode(self):
        self._in_init = False
        try:
            self._check_parameters()
            self.initialize()
        except ModelInputError as exc:
            self._pending_error = str(exc)
            self._refuse(str(exc))
            return
        except Exception as exc:
            self._pending_error = str(exc)
            self._internal_error("fmi2ExitInitializationMode", exc)
            return
        self._initialized = True

    def terminate(self):
        pass

    def do_step(self, current_time: float, step_size: float) -> bool:
        if self._pending_error is not None:
            msg, self._pending_error = self._pending_error, None
            self._refuse(f"at t = {current_time:.6g} s: {msg}")
            return False
        if abs(step_size - self.step_size) > 1e-9 * self.step_size:
            self._refuse(f"communication step {step_size!r} s refused: this FMU steps at a fixed "
                         f"{self.step_size} s (canHandleVariableCommunicationStepSize=false)")
            return False
        try:
            if not self._inputs_within_bounds():
                refused = self._refused_input(current_time)
                if refused is not None:
                    self._refuse(refused)
                    return False
            # the declared step, not the one passed: masters that count time in integer
            # nanoseconds (libcosim) pass it with a last-digit error, and the models must
            # give the same numbers under every master
            self.step(current_time, self.step_size)
        except ModelInputError as exc:
            self._refuse(f"at t = {current_time:.6g} s: {exc}")
            return False
        except Exception as exc:
            self._internal_error(f"fmi2DoStep at t = {current_time:.6g} s", exc)
            return False
        return True

    def _inputs_within_bounds(self) -> bool:
        """The fast check of every step: all Real inputs within [lo, hi] (a missing bound
        is +-_FLOAT_MAX, so NaN and +-inf fail too). False only means "look closer":
        _refused_input decides, with the message."""
        bounds = self._input_bounds
        if bounds is None:
            bounds = self._input_bounds = self._make_input_bounds()
        getter, lows, highs = bounds
        values = getter(self)
        try:
            return all(map(_le, lows, values)) and all(map(_le, values, highs))
        except TypeError:  # not a number: let _refused_input treat it as it always has
            return False

    def _make_input_bounds(self) -> tuple:
        names = [name for name, _, _, _ in self._inputs]
        if len(names) == 1:  # attrgetter of one name returns the value, not a tuple
            name = names[0]

            def getter(obj):
                return (getattr(obj, name),)
        else:
            getter = operator.attrgetter(*names) if names else (lambda obj: ())
        lows = [-_FLOAT_MAX if lo is None else max(lo, -_FLOAT_MAX) for _, lo, _, _ in self._inputs]
        highs = [_FLOAT_MAX if hi is None else min(hi, _FLOAT_MAX) for _, _, hi, _ in self._inputs]
        return getter, lows, highs

    def _refused_input(self, current_time: float) -> str | None:
        """The message for the first refused Real input (not finite, or outside its
        declared range), None if every input is acceptable."""
        for name, lo, hi, unit in self._inputs:
            value = getattr(self, name)
            if not (value == value) or value in (math.inf, -math.inf) or \
                    (lo is not None and value < lo) or (hi is not None and value > hi):
                return (f"at t = {current_time:.6g} s: input {name} = {value!r} {unit} refused: "
                        + ("not a finite number" if not math.isfinite(value) else
                           f"outside its physical range [{lo}, {hi}] {unit}"))
        return None

    def _getter(self, vrs) -> operator.attrgetter:
        key = tuple(vrs)
        g = self._getters.get(key)
        if g is None:
            names = [self._vars[vr].name for vr in key]
            g = operator.attrgetter(*names) if names else (lambda obj: ())
            self._getters[key] = g
        return g

    def _get(self, vrs, cast, call):
        try:
            if len(vrs) == 1 and vrs[0] == ERROR_VR:
                return [self._state_refused()]
            if self._in_init and self._stale:
                self._outputs_in_initialization_mode()
            if len(vrs) == 1:
                return [cast(getattr(self, self._vars[vrs[0]].name))]
            return [cast(v) for v in self._getter(vrs)(self)]
        except Exception as exc:
            self._internal_error(call, exc)
            return [cast()] * len(vrs)

    def get_real(self, vrs):
        try:
            if self._in_init and self._stale:
                self._outputs_in_initialization_mode()
            if len(vrs) == 1:
                return [float(getattr(self, self._vars[vrs[0]].name))]
            # the master asks for the same list every step: the cached getter, looked up inline
            g = self._getters.get(tuple(vrs)) or self._getter(vrs)
            return list(map(float, g(self)))
        except Exception as exc:
            self._internal_error("fmi2GetReal", exc)
            return [math.nan] * len(vrs)

    def get_integer(self, vrs):
        return self._get(vrs, int, "fmi2GetInteger")

    def get_boolean(self, vrs):
        return self._get(vrs, bool, "fmi2GetBoolean")

    def get_string(self, vrs):
        return self._get(vrs, str, "fmi2GetString")

    def set_values(self, vrs, values):
        """fmi2SetReal/Integer/Boolean: the values of the variables vrs (value references)."""
        try:
            # the master sets the same inputs every step: their names, looked up once, and
            # one dict update instead of a setattr per value (the inputs are plain attributes)
            key = tuple(vrs)
            names = self._set_names.get(key, False)
            if names is False:
                names = self._plain_input_names(key)
                if len(self._set_names) < 64:  # (a host could send any number of lists)
                    self._set_names[key] = names
            if names is not None and len(names) == len(values):
                self.__dict__.update(zip(names, values))
                self._stale = True
                return
            setters = self._input_setters()
            for vr, value in zip(vrs, values):
                name = setters[vr]
                if name is None:  # a parameter or not settable: the checked path
                    self._set_checked(self._vars[vr], value)
                    continue
                setattr(self, name, value)  # an input: always settable
                self._stale = True
        except Exception as exc:
            self._internal_error("fmi2Set*", exc)

    def _input_setters(self) -> list[str | None]:
        """Per value reference: the attribute name if it is an input (always settable), else None."""
        if self._setters is None:
            self._setters = [v.name if v.causality == "input" else None for v in self._vars]
        return self._setters

    def _plain_input_names(self, vrs: tuple) -> tuple | None:
        """The names of vrs if every one is an input, else None: a set with a parameter or
        a non-settable variable takes the checked per-value path."""
        setters = self._input_setters()
        if not vrs or any(not 0 <= vr < len(setters) for vr in vrs):
            return None
        names = tuple(setters[vr] for vr in vrs)
        return None if None in names else names

    def _set_checked(self, var: Variable, value) -> None:
        if var.causality not in ("input", "parameter"):
            self._pending_error = f"{var.name} is a {var.causality} and cannot be set"
            self._refuse(self._pending_error)
            return
        if var.causality == "parameter" and self._initialized and var.variability == "fixed":
            self._pending_error = (f"fixed parameter {var.name} cannot change after "
                                   f"initialization (value {value!r} ignored)")
            self._refuse(self._pending_error)
            return
        setattr(self, var.name, value)
        self._stale = True

    set_real = set_integer = set_boolean = set_values

    def set_string(self, vrs, values):
        if len(vrs) == 1 and vrs[0] == INSTANCE_NAME_VR:
            self.instance_name = values[0]
            return
        if len(vrs) == 1 and vrs[0] == DIRECT_VR:
            self._hand_direct = True
            return
        self.set_values(vrs, values)

    # ---- the shim's direct calls --------------------------------------------
    # pythonfmu's binary marshals every call anew (a Python int per value reference, the
    # method looked up by name, the log queue's field names made as strings): about as much
    # as the layer's own get or set. The shim takes these once per instance and calls them
    # itself while the instance steps; every other call still goes through pythonfmu.

    def _direct_calls(self) -> tuple:
        """(this slave, its do_step, its log queue, the block binder), for the shim."""
        return (self, self.do_step, self.log_queue, self._direct_block)

    def _direct_block(self, setting: bool, vrs: tuple):
        """What the shim calls for one block of value references while stepping. A get: a
        callable taking this slave and returning the values as a tuple, in vrs' order (the
        shim converts them as get_real, get_integer and get_boolean do: float, int, bool). A
        set: a callable taking the values as a tuple, doing what set_values does for plain
        inputs; None if a vr is not a plain input (the shim then takes pythonfmu's path, and
        set_values its checked one). The shim has checked the vrs against the layer file."""
        if setting:
            names = self._plain_input_names(tuple(vrs))
            if names is None:
                return None
            update = self.__dict__.update

            def put(values):
                update(zip(names, values))
                self._stale = True
            return put
        names = [self._vars[vr].name for vr in vrs]
        if len(names) == 1:  # attrgetter of one name returns the value, not a tuple
            one = operator.attrgetter(names[0])
            return lambda obj: (one(obj),)
        return operator.attrgetter(*names)

    # ---- FMU state ----------------------------------------------------------
    # A state is (model identifier, GUID, attributes): the identity travels with it, so a
    # state of another FMU (or of another build of this one) is refused by name.

    def _identity(self) -> tuple[str, str]:
        guid = getattr(self, "_guid", None)
        if guid is None:
            guid = self._guid = read_layer(self.resources).get("guid", "")
        return self.model_identifier, guid

    def _get_fmu_state(self):
        if self.__dict__.pop("_hand_direct", False):
            return self._direct_calls()
        skip = self._LAYER_ATTRS | self.state_exclude
        try:
            attrs = {k: copy.deepcopy(v) for k, v in self.__dict__.items() if k not in skip}
            return (*self._identity(), attrs)
        except Exception as exc:
            self._internal_error("fmi2GetFMUstate", exc)
            return _RefusedState(f"fmi2GetFMUstate failed: {exc}")

    def _set_fmu_state(self, state):
        try:
            if isinstance(state, _RefusedState):
                self._refuse(f"fmi2SetFMUstate: {state.reason}")
                return
            ident, guid, attrs = state
            if (ident, guid) != self._identity():
                self._refuse(f"fmi2SetFMUstate: a state of {ident} {guid}, not of this FMU "
                             f"{self.model_identifier} {self._identity()[1]}")
                return
            for k, v in attrs.items():
                setattr(self, k, copy.deepcopy(v))
        except Exception as exc:
            self._internal_error("fmi2SetFMUstate", exc)

    @staticmethod
    def _fmu_state_to_bytes(state) -> bytes:
        if isinstance(state, _RefusedState):
            return b""
        ident, guid, attrs = state
        return state_codec.encode(attrs, ident, guid)

    @classmethod
    def _fmu_state_from_bytes(cls, data: bytes):
        """Never raises (pythonfmu would report fmi2Fatal): a refused state comes back as
        a _RefusedState, and the shim's next read of ERROR_VR logs why and fails the call."""
        try:
            packages = frozenset(c.__module__.split(".")[0] for c in cls.__mro__ if c is not object)
            guid, attrs = state_codec.decode(data, cls.model_identifier, packages)
            return (cls.model_identifier, guid, attrs)
        except state_codec.StateError as exc:
            reason = str(exc)
        except Exception as exc:  # anything the codec did not foresee is still a refusal
            reason = f"{type(exc).__name__}: {exc}"
        refused = _RefusedState(f"fmi2DeSerializeFMUstate: state refused: {reason}")
        cls._last_refused_state = refused
        return refused

    def _state_refused(self) -> bool:
        refused = type(self).__dict__.get("_last_refused_state")
        if refused is None:
            return False
        type(self)._last_refused_state = None
        self._refuse(refused.reason)
        return True

    # ---- checks -------------------------------------------------------------

    def _check_parameters(self) -> None:
        for var in self._vars:
            if var.causality != "parameter" or var.kind not in ("Real", "Integer"):
                continue
            value = getattr(self, var.name)
            if not math.isfinite(value):
                raise ModelInputError(var.name, value, "parameter is not a finite number")
            if var.min is not None and value < var.min:
                raise ModelInputError(var.name, value, f"parameter below its minimum {var.min} {var.unit or ''}")
            if var.max is not None and value > var.max:
                raise ModelInputError(var.name, value, f"parameter above its maximum {var.max} {var.unit or ''}")

    # ---- model description --------------------------------------------------

    def to_xml(self, guid: str, generation_tool: str) -> Element:
        root = Element("fmiModelDescription", dict(
            fmiVersion="2.0", modelName=self.model_identifier, guid=guid,
            description=self.description, author=self.author, version=self.version,
            license=self.license, generationTool=generation_tool,
            variableNamingConvention="flat", numberOfEventIndicators="0"))
        SubElement(root, "CoSimulation", dict(
            modelIdentifier=self.model_identifier, needsExecutionTool="true",
            canHandleVariableCommunicationStepSize="false", canInterpolateInputs="false",
            canBeInstantiatedOnlyOncePerProcess="false", canNotUseMemoryManagementFunctions="true",
            canGetAndSetFMUstate="true", canSerializeFMUstate="true",
            providesDirectionalDerivative="false"))
        used = sorted({v.unit for v in self._vars if v.unit})
        units = SubElement(root, "UnitDefinitions")
        for name in used:
            u = SubElement(units, "Unit", dict(name=name))
            SubElement(u, "BaseUnit", {k: str(e) for k, e in UNITS[name].items()})
            if name in _DISPLAY:
                dname, factor = _DISPLAY[name]
                SubElement(u, "DisplayUnit", dict(name=dname, factor=repr(factor)))
        cats = SubElement(root, "LogCategories")
        for c, d in (("logAll", "all messages"), ("logStatusWarning", "warnings"),
                     ("logStatusDiscard", "discarded steps"), ("logStatusError", "refused input"),
                     ("logStatusFatal", "fatal errors")):
            SubElement(cats, "Category", dict(name=c, description=d))
        SubElement(root, "DefaultExperiment", dict(startTime="0.0", stopTime=repr(self.stop_time),
                                                   stepSize=repr(self.step_size)))
        mv = SubElement(root, "ModelVariables")
        for v in self._vars:
            attrs = dict(name=v.name, valueReference=str(v.vr), description=v.description,
                         causality=v.causality, variability=v.variability)
            if v.causality in ("parameter", "input") or v.initial in ("exact", "approx"):
                if v.causality == "parameter":
                    attrs["initial"] = "exact"
                start = v.start
            else:
                start = None
                if v.initial:
                    attrs["initial"] = v.initial
            sv = SubElement(mv, "ScalarVariable", attrs)
            t = {}
            if v.unit:
                t["unit"] = v.unit
            if v.min is not None:
                t["min"] = repr(float(v.min)) if v.kind == "Real" else str(int(v.min))
            if v.max is not None:
                t["max"] = repr(float(v.max)) if v.kind == "Real" else str(int(v.max))
            if start is not None:
                t["start"] = (repr(float(start)) if v.kind == "Real" else
                              str(bool(start)).lower() if v.kind == "Boolean" else str(start))
            SubElement(sv, v.kind, t)
        ms = SubElement(root, "ModelStructure")
        index = {v.name: v.vr + 1 for v in self._vars}
        outputs = [v for v in self._vars if v.causality == "output"]
        if outputs:
            node = SubElement(ms, "Outputs")
            for v in outputs:
                SubElement(node, "Unknown", self._deps(v, v.depends_on, index))
        initial = [v for v in self._vars if v.causality in ("output", "calculatedParameter")]
        if initial:
            node = SubElement(ms, "InitialUnknowns")
            for v in initial:
                SubElement(node, "Unknown", self._deps(v, v.init_depends_on, index))
        return root

    def _deps(self, v: Variable, deps, index) -> dict:
        attrs = {"index": str(index[v.name])}
        if deps is not None:
            for d in deps:
                if d not in index:
                    raise ValueError(f"{self.model_identifier}: {v.name} depends on unknown variable {d}")
            attrs["dependencies"] = " ".join(str(i) for i in sorted(index[d] for d in deps))
        return attrs
