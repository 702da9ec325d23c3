/*
 * steepland FMI 2.0 shim: the FMU's binary, in front of pythonfmu's export library.
 *
 * pythonfmu 0.7 alone is not safe in an arbitrary FMI host:
 *   - it drops every log message, errors included, unless the host turned debug
 *     logging on, and a Python model can only answer OK, Discard or Fatal;
 *   - after its own fmi2Fatal the instance's Python objects are already released
 *     (its handle_py_exception DECREFs them and keeps the pointers), so any further
 *     call, freeInstance included, touches freed memory; it checks nothing a host
 *     passes (value references, call order, time, GUID, FMU type);
 *   - its library is not linked against libpython: a host without Python cannot load it.
 * This shim keeps a registry of its live instances and their FMI state and checks
 * every call against the layer file the builder wrote (resources/steepland_layer.txt:
 * GUID, fixed step, each variable's type, causality and variability) before pythonfmu
 * sees it; a host mistake is fmi2Error with a message naming the call. The Python
 * layer (steepland/runtime/slave.py) catches every exception and logs it with status
 * error; the shim's logger sees that message and fails the call with fmi2Error, so
 * pythonfmu's fatal path does not run. After fmi2Error (fmi2Fatal) every call but
 * fmi2FreeInstance returns fmi2Error (fmi2Fatal) with a logged reason.
 *
 * In a process without Python the shim loads libpython itself (RTLD_GLOBAL) and starts
 * the interpreter with the program name of the Python recorded at build time, so that
 * a virtual environment's site-packages (numpy) are found; STEEPLAND_LIBPYTHON and
 * STEEPLAND_PYTHON override both. The interpreter and pythonfmu's library stay loaded
 * until the process ends (RTLD_NODELETE, no Py_Finalize): numpy cannot be initialised
 * twice in one process.
 *
 * The exit abort ("corrupted double-linked list", "free(): corrupted unsorted chunks"):
 * pythonfmu keeps its interpreter guard in a global std::shared_ptr whose C++ destructor
 * exit() runs first (a __cxa_atexit handler, registered when the library is loaded), and
 * its ELF destructor (finalizePythonInterpreter, run later by _dl_fini) then assigns to
 * that destroyed shared_ptr, releasing its freed control block a second time. valgrind
 * shows it ("Invalid read ... in finalizePythonInterpreter, 8 bytes inside a block of
 * size 128 free'd ... in __run_exit_handlers"); whether the heap breaks depends on what
 * reused the block, hence about 1 process in 100 in a Python host, every time in a C
 * host. The shim registers an atexit handler after loading the library, so it runs
 * before that destructor and empties the shared_ptr by calling finalizePythonInterpreter
 * itself; the two later calls then find it empty.
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>
#include <wchar.h>

typedef void *fmi2Component;
typedef void *fmi2ComponentEnvironment;
typedef void *fmi2FMUstate;
typedef unsigned int fmi2ValueReference;
typedef double fmi2Real;
typedef int fmi2Integer;
typedef int fmi2Boolean;
typedef char fmi2Char;
typedef const fmi2Char *fmi2String;
typedef char fmi2Byte;
typedef enum { fmi2OK, fmi2Warning, fmi2Discard, fmi2Error, fmi2Fatal, fmi2Pending } fmi2Status;
typedef enum { fmi2ModelExchange, fmi2CoSimulation } fmi2Type;
typedef int fmi2StatusKind;

typedef void (*fmi2CallbackLogger)(fmi2ComponentEnvironment, fmi2String, fmi2Status, fmi2String, fmi2String, ...);
typedef struct {
    fmi2CallbackLogger logger;
    void *(*allocateMemory)(size_t, size_t);
    void (*freeMemory)(void *);
    void (*stepFinished)(fmi2ComponentEnvironment, fmi2Status);
    fmi2ComponentEnvironment componentEnvironment;
} fmi2CallbackFunctions;

#define STEEPLAND_ERROR_VR 2147483647u /* slave.py ERROR_VR */
#define INNER_NAME "pythonfmu-export.so"
#define LAYER_FILE "steepland_layer.txt"
#define STATE_MAGIC "STEEPLAND-FMUSTATE\0\0" /* state_codec.py MAGIC, 20 bytes */
#define STATE_MAGIC_LEN 20
#define STATE_FORMAT 1u
#define REL_TOL 1e-9
#define EXPORT __attribute__((visibility("default")))

/* ---- the layer file: what the FMU declares ------------------------------- */

typedef struct { char kind, causality, variability; } Var;

static struct {
    int loaded;
    char model[256], guid[128], python[4096], libpython[4096], dir[4096];
    double step;
    Var *vars;
    unsigned n_vars;
} layer;

/* the FMU's unzipped folder: this library is <dir>/binaries/<platform>/<id>.so */
static int fmu_dir(char *out, size_t size) {
    Dl_info info;
    if (!dladdr((void *)&fmu_dir, &info) || !info.dli_fname) return 0;
    snprintf(out, size, "%s", info.dli_fname);
    for (int up = 0; up < 3; up++) {
        char *slash = strrchr(out, '/');
        if (!slash) return 0;
        *slash = '\0';
    }
    return 1;
}

static const char *load_layer(void) {
    static char why[4600];
    if (layer.loaded) return NULL;
    if (!fmu_dir(layer.dir, sizeof layer.dir)) return "cannot tell where the FMU's binary lives (dladdr)";
    char path[4200];
    snprintf(path, sizeof path, "%s/resources/%s", layer.dir, LAYER_FILE);
    FILE *f = fopen(path, "r");
    if (!f) {
        snprintf(why, sizeof why, "cannot read %s (the FMU is incomplete)", path);
        return why;
    }
    char line[65536];
    while (fgets(line, sizeof line, f)) {
        line[strcspn(line, "\n")] = '\0';
        char *value = strchr(line, ' ');
        if (!value) continue;
        *value++ = '\0';
        if (!strcmp(line, "model_identifier")) snprintf(layer.model, sizeof layer.model, "%s", value);
        else if (!strcmp(line, "guid")) snprintf(layer.guid, sizeof layer.guid, "%s", value);
        else if (!strcmp(line, "step_size")) layer.step = strtod(value, NULL);
        else if (!strcmp(line, "python")) snprintf(layer.python, sizeof layer.python, "%s", value);
        else if (!strcmp(line, "libpython")) snprintf(layer.libpython, sizeof layer.libpython, "%s", value);
        else if (!strcmp(line, "variables")) {
            /* one token per value reference: kind (RIBS), causality, variability */
            unsigned n = 0;
            for (char *p = value; *p; p++) n += (*p != ' ' && (p == value || p[-1] == ' '));
            free(layer.vars);
            layer.vars = calloc(n ? n : 1, sizeof(Var));
            if (!layer.vars) break;
            unsigned i = 0;
            for (char *tok = strtok(value, " "); tok && i < n; tok = strtok(NULL, " "), i++) {
                if (strlen(tok) != 3) continue;
                layer.vars[i] = (Var){tok[0], tok[1], tok[2]};
            }
            layer.n_vars = i;
        }
    }
    fclose(f);
    if (!layer.vars || !layer.guid[0] || !(layer.step > 0)) {
        snprintf(why, sizeof why, "%s lacks guid, step_size or variables", path);
        return why;
    }
    layer.loaded = 1;
    return NULL;
}

/* ---- instances and their registry --------------------------------------- */

typedef enum { ST_INSTANTIATED, ST_INIT, ST_STEPPING, ST_TERMINATED, ST_ERROR, ST_FATAL, ST_FREED } State;
static const char *STATE_NAME[] = {"instantiated", "initialization mode", "stepping", "terminated",
                                   "error", "fatal", "freed"};
#define IN_(s) (1u << (s))
#define ANY_LIVE (IN_(ST_INSTANTIATED) | IN_(ST_INIT) | IN_(ST_STEPPING) | IN_(ST_TERMINATED))

typedef struct { fmi2FMUstate inner; double next_time; } SavedState;
struct Shim;
typedef struct _object PyObject;

/* One block of value references the host gets or sets while stepping, and the layer's
 * callable for it (NULL: the layer declined, the block takes pythonfmu's path). */
#define DIRECT_BLOCKS 16
typedef struct {
    char kind;
    int setting;
    size_t n;
    fmi2ValueReference *vr;
    PyObject *fn;
} DirectBlock;

/* The layer's direct calls (slave.py _direct_calls), taken once per Python model object. */
typedef struct {
    int tried;                 /* asked since the model object was made (instantiate, reset) */
    PyObject *slave, *do_step, *log_queue, *bind;  /* NULL slave: not available */
    DirectBlock blocks[DIRECT_BLOCKS];
    size_t n_blocks;
} Direct;

/* What pythonfmu's instance logs through. It outlives the Shim that created it: a freed
 * instance's pythonfmu half is kept for the next fmi2Instantiate (see POOL). */
typedef struct {
    fmi2CallbackFunctions callbacks;  /* componentEnvironment: this Link */
    struct Shim *owner;               /* NULL while pooled: messages are dropped */
    fmi2Component inner;
    char *resources;
    fmi2Boolean visible;
} Link;

typedef struct Shim {
    fmi2Component inner;
    Link *link;
    fmi2CallbackFunctions host;       /* copied: the host's struct need not outlive the call */
    char *name;
    State state;
    fmi2Status logged;                /* worst status the inner logged during the current call */
    int probing;                      /* asking for the direct calls: the inner's messages are not the call's */
    char probe_said[256];             /* the inner's first message while probing (why it refused) */
    int direct_warned;                /* the fallback to pythonfmu's path was logged (once per instance) */
    int inner_broken;                 /* pythonfmu returned fmi2Fatal: its instance is half freed */
    char reason[512];                 /* the first error, repeated when later calls are refused */
    double start_time, next_time;     /* next_time NaN: unknown (a deserialised state) */
    int host_debug;
    size_t n_categories;
    char **categories;
    SavedState *states;
    size_t n_states, cap_states;
    Direct direct;
    struct Shim *next;
} Shim;

static Shim *live = NULL;
/* Freed instances stay allocated for a while, so a call on one is recognised (and
 * logged through its own logger) instead of touching freed memory. */
#define GRAVEYARD 64
static Shim *graveyard[GRAVEYARD];
static size_t graveyard_next = 0;

static void shim_log(Shim *s, fmi2Status status, const char *fmt, ...) {
    char msg[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    if (status >= fmi2Error && s && !s->reason[0]) snprintf(s->reason, sizeof s->reason, "%s", msg);
    if (!s || !s->host.logger) {
        fprintf(stderr, "steepland shim: %s\n", msg);
        return;
    }
    /* the host may treat the message as a printf format: escape '%' */
    char escaped[4200];
    size_t j = 0;
    for (size_t i = 0; msg[i] && j + 2 < sizeof escaped; i++) {
        escaped[j++] = msg[i];
        if (msg[i] == '%') escaped[j++] = '%';
    }
    escaped[j] = '\0';
    static const char *cat[] = {"logAll", "logStatusWarning", "logStatusDiscard", "logStatusError",
                                "logStatusFatal", "logAll"};
    s->host.logger(s->host.componentEnvironment, s->name ? s->name : "", status, cat[status], escaped);
}

/* FMI lets a host call different instances from different threads (libcosim steps them
 * in a thread pool): the lists are guarded, never while pythonfmu runs (it takes the GIL,
 * which a calling thread may hold). */
static pthread_mutex_t registry = PTHREAD_MUTEX_INITIALIZER;

static Shim *find_live(fmi2Component c) {
    pthread_mutex_lock(&registry);
    Shim *s = live;
    while (s && s != c) s = s->next;
    pthread_mutex_unlock(&registry);
    return s;
}

static Shim *find_freed(fmi2Component c) {
    Shim *dead = NULL;
    pthread_mutex_lock(&registry);
    for (size_t i = 0; i < GRAVEYARD && !dead; i++)
        if (graveyard[i] && graveyard[i] == c) dead = graveyard[i];
    pthread_mutex_unlock(&registry);
    return dead;
}

static fmi2Status worst(fmi2Status a, fmi2Status b) { return a > b ? a : b; }

/* The gate of every call: the instance is live and in a state that allows the call. */
static Shim *enter(fmi2Component c, const char *call, unsigned allowed, fmi2Status *refused) {
    Shim *s = find_live(c);
    if (!s) {
        Shim *dead = find_freed(c);
        if (dead) shim_log(dead, fmi2Error, "%s on an instance already freed: ignored", call);
        else shim_log(NULL, fmi2Error, "%s on %p, which is not an instance of this FMU: ignored", call, c);
        *refused = fmi2Error;
        return NULL;
    }
    if (s->state == ST_ERROR || s->state == ST_FATAL) {
        *refused = s->state == ST_FATAL ? fmi2Fatal : fmi2Error;
        shim_log(s, *refused, "%s refused: the instance failed earlier and allows only fmi2FreeInstance "
                 "(first error: %s)", call, s->reason);
        return NULL;
    }
    if (!(allowed & IN_(s->state))) {
        shim_log(s, fmi2Error, "%s is not allowed in state %s", call, STATE_NAME[s->state]);
        s->state = ST_ERROR;
        *refused = fmi2Error;
        return NULL;
    }
    s->logged = fmi2OK;
    return s;
}

/* After a forwarded call: the inner status, raised to what the model logged. */
static fmi2Status leave(Shim *s, fmi2Status st) {
    if (st == fmi2Fatal) s->inner_broken = 1;
    st = worst(st, s->logged);
    if (st == fmi2Discard) st = fmi2Error; /* the layer never discards: Discard means "refused" */
    if (st == fmi2Error && s->state != ST_FATAL) s->state = ST_ERROR;
    if (st >= fmi2Fatal) {
        st = fmi2Fatal;
        s->state = ST_FATAL;
    }
    return st;
}

static fmi2Status fail(Shim *s, const char *fmt, ...) {
    char msg[2048];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    shim_log(s, fmi2Error, "%s", msg);
    s->state = ST_ERROR;
    return fmi2Error;
}

/* ---- Python and the inner library ---------------------------------------- */

static void *inner_lib = NULL;
static char load_failure[8192];

#define INNER(name) static void *p_##name = NULL;
#define FMI2_FUNCTIONS(X) \
    X(fmi2Instantiate) X(fmi2FreeInstance) X(fmi2SetupExperiment) \
    X(fmi2EnterInitializationMode) X(fmi2ExitInitializationMode) X(fmi2Terminate) X(fmi2Reset) \
    X(fmi2GetReal) X(fmi2GetInteger) X(fmi2GetBoolean) X(fmi2GetString) \
    X(fmi2SetReal) X(fmi2SetInteger) X(fmi2SetBoolean) X(fmi2SetString) \
    X(fmi2GetFMUstate) X(fmi2SetFMUstate) X(fmi2FreeFMUstate) X(fmi2SerializedFMUstateSize) \
    X(fmi2SerializeFMUstate) X(fmi2DeSerializeFMUstate) X(fmi2DoStep)
FMI2_FUNCTIONS(INNER)

/* The pieces of the Python C API the shim needs, resolved at run time: the shim
 * itself must load in a process that has no libpython. */

static int python_error_text(void *py, char *out, size_t size) {
    void (*fetch)(PyObject **, PyObject **, PyObject **) = dlsym(py, "PyErr_Fetch");
    PyObject *(*str)(PyObject *) = dlsym(py, "PyObject_Str");
    const char *(*utf8)(PyObject *) = dlsym(py, "PyUnicode_AsUTF8");
    void (*clear)(void) = dlsym(py, "PyErr_Clear");
    if (!fetch || !str || !utf8) return 0;
    PyObject *type = NULL, *value = NULL, *tb = NULL;
    fetch(&type, &value, &tb);
    PyObject *text = value ? str(value) : NULL;
    const char *t = text ? utf8(text) : NULL;
    snprintf(out, size, "%s", t ? t : "unknown error");
    if (clear) clear();
    return 1;
}

/* NULL when Python runs in this process (it may have been there already); otherwise
 * why not, with what was tried and what to set. */
static const char *ensure_python(void) {
    static int done = 0;
    if (done) return load_failure[0] ? load_failure : NULL;
    done = 1;
    if (dlsym(RTLD_DEFAULT, "Py_IsInitialized")) return NULL; /* a Python host, or Python loaded */
    const char *lib = getenv("STEEPLAND_LIBPYTHON");
    const char *from_lib = "STEEPLAND_LIBPYTHON";
    if (!lib || !*lib) lib = layer.libpython, from_lib = "recorded at build time";
    const char *exe = getenv("STEEPLAND_PYTHON");
    const char *from_exe = "STEEPLAND_PYTHON";
    if (!exe || !*exe) exe = layer.python, from_exe = "recorded at build time";
    if (!*lib) {
        snprintf(load_failure, sizeof load_failure,
                 "steepland shim: this process has no Python and the FMU records no libpython: set "
                 "STEEPLAND_LIBPYTHON to a libpython3.11 shared library and STEEPLAND_PYTHON to the "
                 "python3.11 (or virtual environment's bin/python) that has numpy");
        return load_failure;
    }
    void *py = dlopen(lib, RTLD_NOW | RTLD_GLOBAL | RTLD_NODELETE);
    if (!py) {
        snprintf(load_failure, sizeof load_failure,
                 "steepland shim: this process has no Python; loading libpython %s (%s) failed: %s. "
                 "Set STEEPLAND_LIBPYTHON to the path of a libpython3.11 shared library (python3.11 -c "
                 "\"import sysconfig; print(sysconfig.get_config_var('LIBDIR'))\" shows its folder)",
                 lib, from_lib, dlerror());
        return load_failure;
    }
    int (*is_initialized)(void) = dlsym(py, "Py_IsInitialized");
    void (*set_program_name)(const wchar_t *) = dlsym(py, "Py_SetProgramName");
    wchar_t *(*decode_locale)(const char *, size_t *) = dlsym(py, "Py_DecodeLocale");
    void (*initialize)(int) = dlsym(py, "Py_InitializeEx");
    PyObject *(*import)(const char *) = dlsym(py, "PyImport_ImportModule");
    void *(*save_thread)(void) = dlsym(py, "PyEval_SaveThread");
    if (!is_initialized || !set_program_name || !decode_locale || !initialize || !import || !save_thread) {
        snprintf(load_failure, sizeof load_failure,
                 "steepland shim: %s (%s) is not a usable libpython3 (missing Py_InitializeEx or "
                 "another entry point); set STEEPLAND_LIBPYTHON", lib, from_lib);
        return load_failure;
    }
    if (is_initialized()) return NULL;
    if (!*exe || access(exe, X_OK) != 0) {
        snprintf(load_failure, sizeof load_failure,
                 "steepland shim: the Python interpreter '%s' (%s) is not an executable file; set "
                 "STEEPLAND_PYTHON to the python3.11 (or virtual environment's bin/python) that has numpy",
                 exe, from_exe);
        return load_failure;
    }
    /* the program name decides sys.prefix: a venv's bin/python brings its site-packages */
    set_program_name(decode_locale(exe, NULL)); /* kept for the life of the interpreter */
    initialize(0);                              /* 0: leave the host's signal handlers alone */
    PyObject *numpy = import("numpy");
    if (!numpy) {
        char err[1024];
        python_error_text(py, err, sizeof err);
        snprintf(load_failure, sizeof load_failure,
                 "steepland shim: the embedded Python started from libpython %s (%s) with interpreter "
                 "%s (%s) cannot import numpy: %s. Set STEEPLAND_PYTHON to a python3.11 or a virtual "
                 "environment's bin/python that has numpy", lib, from_lib, exe, from_exe, err);
        save_thread();
        return load_failure;
    }
    save_thread(); /* pythonfmu takes the GIL with PyGILState_Ensure on every call */
    return NULL;
}

static void (*p_finalize)(void) = NULL;

static void release_python_guard(void) {
    if (p_finalize) p_finalize();
}

static const char *load_inner(void) {
    static char why[4600];
    if (inner_lib) return NULL;
    const char *py = ensure_python();
    if (py) return py;
    char path[4200];
    snprintf(path, sizeof path, "%s/binaries/linux64/%s", layer.dir, INNER_NAME);
    inner_lib = dlopen(path, RTLD_NOW | RTLD_LOCAL | RTLD_NODELETE);
    if (!inner_lib) {
        snprintf(why, sizeof why, "steepland shim: cannot load the pythonfmu library %s: %s", path, dlerror());
        return why;
    }
#define RESOLVE(name) p_##name = dlsym(inner_lib, #name);
    FMI2_FUNCTIONS(RESOLVE)
    p_finalize = (void (*)(void))dlsym(inner_lib, "finalizePythonInterpreter");
    if (!p_fmi2Instantiate || !p_fmi2DoStep || !p_finalize) {
        inner_lib = NULL;
        snprintf(why, sizeof why, "steepland shim: %s lacks the FMI 2.0 functions or "
                 "finalizePythonInterpreter (not pythonfmu 0.7?)", path);
        return why;
    }
    /* registered after the library's own static destructors: runs before them */
    atexit(release_python_guard);
    return NULL;
}

/* ---- logging from the inner library -------------------------------------- */

static int category_wanted(const Shim *s, fmi2String category) {
    if (!s->host_debug) return 0;
    if (s->n_categories == 0) return 1;
    for (size_t i = 0; i < s->n_categories; i++)
        if (category && strcmp(s->categories[i], category) == 0) return 1;
    return 0;
}

static void inner_logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                         fmi2String category, fmi2String message, ...) {
    Shim *s = env ? ((Link *)env)->owner : NULL;
    (void)name;
    if (!s || !message) return;
    if (s->probing) {
        s->probing = 2; /* the layer refused: it has no direct calls */
        if (!s->probe_said[0]) snprintf(s->probe_said, sizeof s->probe_said, "%s", message);
        return;
    }
    if (status > s->logged && status <= fmi2Fatal) s->logged = status;
    if (status >= fmi2Error && !s->reason[0]) snprintf(s->reason, sizeof s->reason, "%s", message);
    if (!s->host.logger) return;
    if (status < fmi2Warning && !category_wanted(s, category)) return;
    size_t n = strlen(message), extra = 0;
    for (size_t i = 0; i < n; i++) extra += message[i] == '%';
    char *escaped = malloc(n + extra + 1);
    if (!escaped) return;
    for (size_t i = 0, j = 0; i <= n; i++) {
        escaped[j++] = message[i];
        if (message[i] == '%') escaped[j++] = '%';
    }
    s->host.logger(s->host.componentEnvironment, s->name, status, category ? category : "", escaped);
    free(escaped);
}

static void free_categories(Shim *s) {
    for (size_t i = 0; i < s->n_categories; i++) free(s->categories[i]);
    free(s->categories);
    s->categories = NULL;
    s->n_categories = 0;
}

/* ---- instantiate and free ------------------------------------------------- */

#define CALL(name, ...) (((fmi2Status(*)())p_##name)(__VA_ARGS__))

/* ---- direct calls ------------------------------------------------------------
 * pythonfmu's binary marshals every call anew: a Python int per value reference through
 * Py_BuildValue, the method looked up by its name, the log queue's field names made as
 * strings; and the layer's get_real then makes a tuple of the value references to find its
 * cached getter. About as much work as the layer's own get or set, on every call of the
 * hot loop. So while an instance steps, the shim calls the layer's callables itself
 * (slave.py, _direct_calls): do_step with the two times, and per block of value references
 * one callable the layer made once for it (an attrgetter for a get, a dict update for a
 * set); it drains the log queue after each call as pythonfmu does. They are taken once per
 * Python model object: the shim sets the reserved String DIRECT_VR, and the next
 * fmi2GetFMUstate of pythonfmu (which returns what the layer's _get_fmu_state returns, as
 * a new reference, and takes nothing else from it) hands them over. The same Python code
 * computes the same values; every other call, and every call outside the stepping state,
 * takes pythonfmu's path, and so does a block the layer declines (a set of parameters). */
#define STEEPLAND_DIRECT_VR 2147483645u /* slave.py DIRECT_VR */

static struct {
    int resolved, ok;
    int (*gil_ensure)(void);
    void (*gil_release)(int);
    void (*incref)(PyObject *);
    void (*decref)(PyObject *);
    PyObject *(*vectorcall)(PyObject *, PyObject *const *, size_t, PyObject *);
    PyObject *(*float_from)(double);
    double (*float_as)(PyObject *);
    PyObject *(*long_from)(long);
    long (*long_as)(PyObject *);
    PyObject *(*number_long)(PyObject *);
    PyObject *(*bool_from)(long);
    int (*is_true)(PyObject *);
    PyObject *(*tuple_new)(ptrdiff_t);
    int (*tuple_set)(PyObject *, ptrdiff_t, PyObject *);
    ptrdiff_t (*tuple_size)(PyObject *);
    PyObject *(*tuple_get)(PyObject *, ptrdiff_t);
    ptrdiff_t (*list_size)(PyObject *);
    PyObject *(*list_get)(PyObject *, ptrdiff_t);
    int (*list_set_slice)(PyObject *, ptrdiff_t, ptrdiff_t, PyObject *);
    PyObject *(*getattr)(PyObject *, const char *);
    const char *(*utf8)(PyObject *);
    PyObject *(*err_occurred)(void);
    void (*err_clear)(void);
    PyObject *none;
} py;

/* the Python C API of the process's interpreter (a Python host's, or the one ensure_python loaded) */
static int py_resolve(void) {
    pthread_mutex_lock(&registry);
    if (!py.resolved) {
        py.resolved = 1;
        py.ok = 1;
#define PYSYM(field, name) \
    if (py.ok && !(*(void **)&py.field = dlsym(RTLD_DEFAULT, name))) py.ok = 0;
        PYSYM(gil_ensure, "PyGILState_Ensure") PYSYM(gil_release, "PyGILState_Release")
        PYSYM(incref, "Py_IncRef") PYSYM(decref, "Py_DecRef") PYSYM(vectorcall, "PyObject_Vectorcall")
        PYSYM(float_from, "PyFloat_FromDouble") PYSYM(float_as, "PyFloat_AsDouble")
        PYSYM(long_from, "PyLong_FromLong") PYSYM(long_as, "PyLong_AsLong") PYSYM(number_long, "PyNumber_Long")
        PYSYM(bool_from, "PyBool_FromLong") PYSYM(is_true, "PyObject_IsTrue") PYSYM(tuple_new, "PyTuple_New")
        PYSYM(tuple_set, "PyTuple_SetItem") PYSYM(tuple_size, "PyTuple_Size") PYSYM(tuple_get, "PyTuple_GetItem")
        PYSYM(list_size, "PyList_Size") PYSYM(list_get, "PyList_GetItem") PYSYM(list_set_slice, "PyList_SetSlice")
        PYSYM(getattr, "PyObject_GetAttrString") PYSYM(utf8, "PyUnicode_AsUTF8")
        PYSYM(err_occurred, "PyErr_Occurred") PYSYM(err_clear, "PyErr_Clear") PYSYM(none, "_Py_NoneStruct")
#undef PYSYM
    }
    int ok = py.ok;
    pthread_mutex_unlock(&registry);
    return ok;
}

/* The layer's log messages, as pythonfmu's clearLogBuffer passes them on (GIL held). */
static void direct_drain(Shim *s) {
    PyObject *queue = s->direct.log_queue;
    ptrdiff_t n = py.list_size(queue);
    for (ptrdiff_t i = 0; i < n; i++) {
        PyObject *m = py.list_get(queue, i);
        PyObject *status = m ? py.getattr(m, "status") : NULL;
        PyObject *category = m ? py.getattr(m, "category") : NULL;
        PyObject *msg = m ? py.getattr(m, "msg") : NULL;
        long st = status ? py.long_as(status) : (long)fmi2Error;
        const char *cat = category ? py.utf8(category) : NULL;
        const char *text = msg ? py.utf8(msg) : NULL;
        py.err_clear();
        inner_logger(s->link, s->name, st >= fmi2OK && st <= fmi2Fatal ? (fmi2Status)st : fmi2Error,
                     cat ? cat : "", text ? text : "(a log message the shim could not read)");
        if (status) py.decref(status);
        if (category) py.decref(category);
        if (msg) py.decref(msg);
    }
    if (n > 0) py.list_set_slice(queue, 0, n, NULL);
    py.err_clear();
}

/* A direct call raised (the layer catches what the model raises, so this is the layer's own
 * failure): fmi2Error with the exception's text (GIL held). */
static fmi2Status direct_raised(Shim *s, const char *call) {
    char err[1024];
    if (!python_error_text(RTLD_DEFAULT, err, sizeof err)) snprintf(err, sizeof err, "unknown error");
    direct_drain(s);
    return fail(s, "%s: the FMU layer raised %s", call, err);
}

/* The instance keeps pythonfmu's path: the same results, only slower. Said once per instance
 * (not again after fmi2Reset), as a warning: the host did not ask for it, and its speed
 * figures are not this build's. */
static void direct_unavailable(Shim *s, const char *why) {
    if (s->direct_warned) return;
    s->direct_warned = 1;
    shim_log(s, fmi2Warning, "the shim's direct calls are not available (%s): this instance steps "
             "through pythonfmu's slower path, with the same results", why);
}

/* Whether the direct calls of s's Python model object are at hand; asks the layer once. */
static int direct_ready(Shim *s) {
    Direct *d = &s->direct;
    if (d->slave) return 1;
    if (d->tried) return 0;
    d->tried = 1;
    if (!py_resolve()) {
        direct_unavailable(s, "the Python C API is not visible in this process");
        return 0;
    }
    fmi2ValueReference vr = STEEPLAND_DIRECT_VR;
    fmi2String none = "";
    fmi2FMUstate handed = NULL;
    /* A layer without direct calls (another build's modules, which pythonfmu's one interpreter
     * per process may run instead of this FMU's own) refuses the String with a logged error:
     * that message is not the call's (it is kept for the warning), and the instance keeps
     * pythonfmu's path. */
    s->probing = 1;
    s->probe_said[0] = '\0';
    int asked = CALL(fmi2SetString, s->inner, &vr, (size_t)1, &none) == fmi2OK && s->probing == 1;
    if (asked && (CALL(fmi2GetFMUstate, s->inner, &handed) != fmi2OK || s->probing != 1)) handed = NULL;
    s->probing = 0;
    if (!handed) {
        char why[400];
        snprintf(why, sizeof why, "the Python layer %s: %s; another build's modules loaded first in "
                 "this process?", asked ? "handed none" : "refused to hand them",
                 s->probe_said[0] ? s->probe_said : "no message");
        direct_unavailable(s, why);
        return 0;
    }
    int gil = py.gil_ensure();
    PyObject *calls = (PyObject *)handed;
    if (py.tuple_size(calls) == 4) {
        PyObject **into[4] = {&d->slave, &d->do_step, &d->log_queue, &d->bind};
        for (int i = 0; i < 4; i++) {
            *into[i] = py.tuple_get(calls, i);
            py.incref(*into[i]);
        }
    }
    py.err_clear();
    py.decref(calls);
    py.gil_release(gil);
    if (!d->slave) direct_unavailable(s, "the Python layer's answer is not its four direct calls");
    return d->slave != NULL;
}

/* Drops the direct calls (before fmi2Reset makes a new model object, and at fmi2FreeInstance). */
static void direct_release(Shim *s) {
    Direct *d = &s->direct;
    if (d->slave) {
        int gil = py.gil_ensure();
        for (size_t i = 0; i < d->n_blocks; i++)
            if (d->blocks[i].fn) py.decref(d->blocks[i].fn);
        py.decref(d->slave);
        py.decref(d->do_step);
        py.decref(d->log_queue);
        py.decref(d->bind);
        py.gil_release(gil);
    }
    for (size_t i = 0; i < d->n_blocks; i++) free(d->blocks[i].vr);
    memset(d, 0, sizeof *d);
}

/* The layer's callable for a block of value references, made on its first use (GIL held);
 * NULL: pythonfmu's path (the layer declined, or the table is full). */
static PyObject *direct_block(Shim *s, char kind, int setting, const fmi2ValueReference vr[], size_t n) {
    Direct *d = &s->direct;
    for (size_t i = 0; i < d->n_blocks; i++) {
        DirectBlock *b = &d->blocks[i];
        if (b->n == n && b->kind == kind && b->setting == setting && memcmp(b->vr, vr, n * sizeof *vr) == 0)
            return b->fn;
    }
    if (d->n_blocks == DIRECT_BLOCKS) return NULL;
    fmi2ValueReference *copy = malloc(n * sizeof *vr);
    PyObject *vrs = py.tuple_new((ptrdiff_t)n);
    if (!copy || !vrs) {
        free(copy);
        if (vrs) py.decref(vrs);
        py.err_clear();
        return NULL;
    }
    memcpy(copy, vr, n * sizeof *vr);
    for (size_t i = 0; i < n; i++) py.tuple_set(vrs, (ptrdiff_t)i, py.long_from((long)vr[i]));
    PyObject *args[2] = {py.bool_from(setting), vrs};
    PyObject *fn = py.vectorcall(d->bind, args, 2, NULL);
    py.decref(args[0]);
    py.decref(vrs);
    py.err_clear();
    if (fn == py.none) {
        py.decref(fn);
        fn = NULL;
    }
    d->blocks[d->n_blocks++] = (DirectBlock){kind, setting, n, copy, fn};
    return fn;
}

/* A get or set of a stepping instance through the layer's callable for its block: 1 with the
 * call's status in *out, or 0 if it must take pythonfmu's path. */
static int direct_io(Shim *s, const char *call, char kind, int setting, const fmi2ValueReference vr[], size_t n,
                     void *values, fmi2Status *out) {
    if (s->state != ST_STEPPING || kind == 'S' || !direct_ready(s)) return 0;
    int gil = py.gil_ensure();
    PyObject *fn = direct_block(s, kind, setting, vr, n);
    if (!fn) {
        py.gil_release(gil);
        return 0;
    }
    fmi2Status st = fmi2OK;
    if (setting) {
        /* the values as pythonfmu makes them: float, int, bool */
        PyObject *vals = py.tuple_new((ptrdiff_t)n);
        for (size_t i = 0; vals && i < n; i++) {
            PyObject *x = kind == 'R'   ? py.float_from(((const fmi2Real *)values)[i])
                          : kind == 'B' ? py.bool_from(((const fmi2Boolean *)values)[i])
                                        : py.long_from(((const fmi2Integer *)values)[i]);
            py.tuple_set(vals, (ptrdiff_t)i, x);
        }
        PyObject *res = vals ? py.vectorcall(fn, &vals, 1, NULL) : NULL;
        if (vals) py.decref(vals);
        if (!res) st = direct_raised(s, call);
        else py.decref(res);
    } else {
        PyObject *res = py.vectorcall(fn, &s->direct.slave, 1, NULL);
        if (!res) st = direct_raised(s, call);
        else if (py.tuple_size(res) != (ptrdiff_t)n) {
            py.err_clear();
            st = fail(s, "%s: the FMU layer gave %zd values for %zu value references", call,
                      py.tuple_size(res), n);
        } else {
            /* converted as get_real, get_integer and get_boolean do: float(v), int(v), bool(v) */
            for (size_t i = 0; i < n && st == fmi2OK; i++) {
                PyObject *x = py.tuple_get(res, (ptrdiff_t)i);
                if (kind == 'R') {
                    double v = py.float_as(x);
                    if (v == -1.0 && py.err_occurred()) st = direct_raised(s, call);
                    ((fmi2Real *)values)[i] = v;
                } else if (kind == 'B') {
                    int v = py.is_true(x);
                    if (v < 0) st = direct_raised(s, call);
                    ((fmi2Boolean *)values)[i] = v > 0;
                } else {
                    PyObject *as_int = py.number_long(x);
                    long v = as_int ? py.long_as(as_int) : -1;
                    if (as_int) py.decref(as_int);
                    if (v == -1 && py.err_occurred()) st = direct_raised(s, call);
                    ((fmi2Integer *)values)[i] = (fmi2Integer)v;
                }
            }
        }
        if (res) py.decref(res);
    }
    direct_drain(s);
    py.gil_release(gil);
    *out = leave(s, st);
    return 1;
}

/* fmi2DoStep through the layer's do_step: 1 with the status in *out, 0 for pythonfmu's path. */
static int direct_step(Shim *s, double t, double h, fmi2Status *out) {
    if (!direct_ready(s)) return 0;
    int gil = py.gil_ensure();
    PyObject *args[2] = {py.float_from(t), py.float_from(h)};
    PyObject *res = args[0] && args[1] ? py.vectorcall(s->direct.do_step, args, 2, NULL) : NULL;
    for (int i = 0; i < 2; i++)
        if (args[i]) py.decref(args[i]);
    fmi2Status st;
    if (!res) st = direct_raised(s, "fmi2DoStep");
    else {
        int ok = py.is_true(res);
        py.decref(res);
        st = ok > 0 ? fmi2OK : fmi2Discard; /* as pythonfmu: a step the layer refused is Discard */
        py.err_clear();
    }
    direct_drain(s);
    py.gil_release(gil);
    *out = leave(s, st);
    return 1;
}

/* pythonfmu 0.7 leaks 2.6-3.7 kB per fmi2Instantiate (its findClass re-executes the entry
 * module, inserts the resources folder into sys.path again and never releases the class
 * reprs it parses). A freed instance's pythonfmu half is therefore kept and reused by
 * the next fmi2Instantiate of the same resources, through pythonfmu's fmi2Reset, which
 * makes a fresh Python model object; its name comes through a reserved String. */
#define POOL 16
#define STEEPLAND_NAME_VR 2147483646u /* slave.py INSTANCE_NAME_VR */
static Link *pool[POOL];
static size_t n_pool = 0;

static Link *from_pool(fmi2String resources, fmi2Boolean visible) {
    Link *found = NULL;
    pthread_mutex_lock(&registry);
    for (size_t i = n_pool; i-- > 0 && !found;) {
        Link *l = pool[i];
        if (l->visible == visible && strcmp(l->resources, resources) == 0) {
            pool[i] = pool[--n_pool];
            found = l;
        }
    }
    pthread_mutex_unlock(&registry);
    return found;
}

static void free_link(Link *l) {
    if (l->inner) ((void (*)(fmi2Component))p_fmi2FreeInstance)(l->inner);
    free(l->resources);
    free(l);
}

/* a pooled pythonfmu instance, reset and renamed for s; 0 if there is none or it failed */
static int reuse(Shim *s, fmi2String resources, fmi2Boolean visible) {
    Link *l = from_pool(resources, visible);
    if (!l) return 0;
    l->owner = s;
    s->link = l;
    s->inner = l->inner;
    s->logged = fmi2OK;
    fmi2ValueReference vr = STEEPLAND_NAME_VR;
    fmi2String name = s->name;
    fmi2Status st = CALL(fmi2Reset, l->inner);
    if (st == fmi2OK && s->logged == fmi2OK) st = CALL(fmi2SetString, l->inner, &vr, (size_t)1, &name);
    if (st == fmi2OK && s->logged == fmi2OK) return 1;
    if (st == fmi2Fatal) l->inner = NULL; /* half freed by pythonfmu: leave it */
    free_link(l);
    s->link = NULL;
    s->inner = NULL;
    s->reason[0] = '\0';
    return 0;
}

EXPORT const char *fmi2GetTypesPlatform(void) { return "default"; }
EXPORT const char *fmi2GetVersion(void) { return "2.0"; }

EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String guid,
                                     fmi2String resources, const fmi2CallbackFunctions *functions,
                                     fmi2Boolean visible, fmi2Boolean loggingOn) {
    Shim probe = {0}; /* logs through the host's logger before an instance exists */
    if (functions) probe.host = *functions;
    probe.name = (char *)(instanceName ? instanceName : "");
    const char *why = load_layer();
    if (why) {
        shim_log(&probe, fmi2Error, "fmi2Instantiate: %s", why);
        return NULL;
    }
    if (!instanceName || !*instanceName) {
        shim_log(&probe, fmi2Error, "fmi2Instantiate: the instance name is empty");
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        shim_log(&probe, fmi2Error, "fmi2Instantiate: %s is a Co-Simulation FMU; fmuType %d (%s) refused",
                 layer.model, (int)fmuType, fmuType == fmi2ModelExchange ? "Model Exchange" : "unknown");
        return NULL;
    }
    if (!guid || strcmp(guid, layer.guid) != 0) {
        shim_log(&probe, fmi2Error, "fmi2Instantiate: GUID %s is not this FMU's %s (another build of %s?)",
                 guid ? guid : "(null)", layer.guid, layer.model);
        return NULL;
    }
    if (!resources) {
        shim_log(&probe, fmi2Error, "fmi2Instantiate: no resource location");
        return NULL;
    }
    why = load_inner();
    if (why) {
        shim_log(&probe, fmi2Error, "fmi2Instantiate: %s", why);
        return NULL;
    }
    Shim *s = calloc(1, sizeof(Shim));
    if (!s || !(s->name = strdup(instanceName))) {
        free(s);
        shim_log(&probe, fmi2Error, "fmi2Instantiate: out of memory");
        return NULL;
    }
    s->host = probe.host;
    s->host_debug = loggingOn;
    s->state = ST_INSTANTIATED;
    if (!reuse(s, resources, visible)) {
        Link *l = calloc(1, sizeof(Link));
        if (!l || !(l->resources = strdup(resources))) {
            free(l);
            free(s->name);
            free(s);
            shim_log(&probe, fmi2Error, "fmi2Instantiate: out of memory");
            return NULL;
        }
        l->callbacks = (fmi2CallbackFunctions){inner_logger, calloc, free, NULL, l};
        l->owner = s;
        l->visible = visible;
        s->link = l;
        s->inner = l->inner = ((fmi2Component(*)(fmi2String, fmi2Type, fmi2String, fmi2String,
                                                 const fmi2CallbackFunctions *, fmi2Boolean, fmi2Boolean))
                                   p_fmi2Instantiate)(instanceName, fmuType, guid, resources, &l->callbacks,
                                                      visible, 1);
        if (!s->inner) {
            shim_log(&probe, fmi2Error, "fmi2Instantiate: the Python model could not be created (%s)",
                     s->reason[0] ? s->reason : "see the messages above");
            free(l->resources);
            free(l); /* pythonfmu's half, if any, was never returned: nothing else to free */
            free(s->name);
            free(s);
            return NULL;
        }
    }
    pthread_mutex_lock(&registry);
    s->next = live;
    live = s;
    pthread_mutex_unlock(&registry);
    return s;
}

EXPORT void fmi2FreeInstance(fmi2Component c) {
    if (!c) return;
    Shim *s = find_live(c);
    if (!s) {
        Shim *dead = find_freed(c);
        if (dead) shim_log(dead, fmi2Warning, "fmi2FreeInstance: instance already freed: ignored");
        else shim_log(NULL, fmi2Warning, "fmi2FreeInstance(%p): not an instance of this FMU: ignored", c);
        return;
    }
    pthread_mutex_lock(&registry);
    for (Shim **p = &live; *p; p = &(*p)->next)
        if (*p == s) {
            *p = s->next;
            break;
        }
    pthread_mutex_unlock(&registry);
    direct_release(s);
    Link *l = s->link;
    l->owner = NULL;
    if (s->inner_broken) {
        shim_log(s, fmi2Warning, "fmi2FreeInstance: pythonfmu failed fatally in this instance; its "
                 "remains are left allocated rather than freed twice");
        l->inner = NULL;
        free_link(l);
    } else {
        for (size_t i = 0; i < s->n_states; i++) CALL(fmi2FreeFMUstate, s->inner, &s->states[i].inner);
        pthread_mutex_lock(&registry);
        int pooled = n_pool < POOL;
        if (pooled) pool[n_pool++] = l;
        pthread_mutex_unlock(&registry);
        if (!pooled) free_link(l);
    }
    s->link = NULL;
    free(s->states);
    s->states = NULL;
    s->n_states = s->cap_states = 0;
    free_categories(s);
    s->state = ST_FREED;
    s->inner = NULL;
    pthread_mutex_lock(&registry);
    Shim *evicted = graveyard[graveyard_next];
    graveyard[graveyard_next] = s;
    graveyard_next = (graveyard_next + 1) % GRAVEYARD;
    pthread_mutex_unlock(&registry);
    if (evicted) {
        free(evicted->name);
        free(evicted);
    }
}

/* ---- the calls ------------------------------------------------------------ */

EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean on, size_t n, const fmi2String cats[]) {
    fmi2Status st;
    Shim *s = enter(c, "fmi2SetDebugLogging", ANY_LIVE, &st);
    if (!s) return st;
    free_categories(s);
    s->host_debug = on;
    if (n > 0 && cats) {
        s->categories = calloc(n, sizeof(char *));
        if (!s->categories) return fail(s, "fmi2SetDebugLogging: out of memory");
        for (size_t i = 0; i < n; i++) s->categories[i] = strdup(cats[i] ? cats[i] : "");
        s->n_categories = n;
    }
    return fmi2OK;
}

EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean tolDef, fmi2Real tol, fmi2Real start,
                                      fmi2Boolean stopDef, fmi2Real stop) {
    fmi2Status st;
    Shim *s = enter(c, "fmi2SetupExperiment", IN_(ST_INSTANTIATED), &st);
    if (!s) return st;
    if (!isfinite(start) || (stopDef && !(stop >= start)))
        return fail(s, "fmi2SetupExperiment: start time %.17g, stop time %.17g refused", start, stop);
    s->start_time = start;
    return leave(s, ((fmi2Status(*)(fmi2Component, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real))
                         p_fmi2SetupExperiment)(s->inner, tolDef, tol, start, stopDef, stop));
}

/* A call that moves the instance to state `to` when it succeeds. */
static fmi2Status transition(fmi2Component c, const char *call, unsigned allowed, void *fn, State to) {
    fmi2Status st;
    Shim *s = enter(c, call, allowed, &st);
    if (!s) return st;
    if (to == ST_INSTANTIATED) direct_release(s); /* fmi2Reset makes a new Python model object */
    st = leave(s, ((fmi2Status(*)(fmi2Component))fn)(s->inner));
    if (st <= fmi2Warning) {
        s->state = to;
        if (to == ST_INSTANTIATED) s->start_time = 0.0; /* fmi2Reset */
        s->next_time = s->start_time;
    }
    return st;
}

EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    return transition(c, "fmi2EnterInitializationMode", IN_(ST_INSTANTIATED), p_fmi2EnterInitializationMode,
                      ST_INIT);
}
EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    return transition(c, "fmi2ExitInitializationMode", IN_(ST_INIT), p_fmi2ExitInitializationMode, ST_STEPPING);
}
EXPORT fmi2Status fmi2Terminate(fmi2Component c) {
    return transition(c, "fmi2Terminate", IN_(ST_STEPPING), p_fmi2Terminate, ST_TERMINATED);
}
EXPORT fmi2Status fmi2Reset(fmi2Component c) {
    return transition(c, "fmi2Reset", ANY_LIVE, p_fmi2Reset, ST_INSTANTIATED);
}

/* value references: known, of the call's type, and (for a setter) settable now */
static const char *KIND_NAME(char k) {
    return k == 'R' ? "Real" : k == 'I' ? "Integer" : k == 'B' ? "Boolean" : k == 'S' ? "String" : "?";
}

static int check_vrs(Shim *s, const char *call, char kind, int setting, const fmi2ValueReference vr[],
                     size_t n, const void *values) {
    if (n > 0 && (!vr || !values)) {
        fail(s, "%s: %zu values but a NULL array", call, n);
        return 0;
    }
    for (size_t i = 0; i < n; i++) {
        if (vr[i] >= layer.n_vars) {
            fail(s, "%s: value reference %u is not a variable of %s (0..%u)", call, vr[i], layer.model,
                 layer.n_vars - 1);
            return 0;
        }
        const Var *v = &layer.vars[vr[i]];
        if (v->kind != kind) {
            fail(s, "%s: value reference %u is a %s variable, not a %s", call, vr[i], KIND_NAME(v->kind),
                 KIND_NAME(kind));
            return 0;
        }
        if (!setting) continue;
        int input = v->causality == 'i', param = v->causality == 'p';
        if (!input && !param) {
            static const char *CAUS[128] = {['o'] = "an output", ['l'] = "a local variable",
                                            ['c'] = "a calculated parameter", ['n'] = "the independent variable"};
            const char *what = CAUS[(unsigned char)v->causality & 127];
            fail(s, "%s: value reference %u is %s and cannot be set", call, vr[i], what ? what : "not settable");
            return 0;
        }
        if (v->variability == 'c' ||
            (param && v->variability == 'f' && s->state != ST_INSTANTIATED && s->state != ST_INIT)) {
            fail(s, "%s: value reference %u is a %s parameter: it cannot be set in state %s", call, vr[i],
                 v->variability == 'c' ? "constant" : "fixed", STATE_NAME[s->state]);
            return 0;
        }
    }
    return 1;
}

#define GETTABLE (IN_(ST_INIT) | IN_(ST_STEPPING) | IN_(ST_TERMINATED))
#define SETTABLE (IN_(ST_INSTANTIATED) | IN_(ST_INIT) | IN_(ST_STEPPING))
#define GETSET(name, T, kind, setting, allowed) \
    EXPORT fmi2Status name(fmi2Component c, const fmi2ValueReference vr[], size_t n, T v[]) { \
        fmi2Status st; \
        Shim *s = enter(c, #name, allowed, &st); \
        if (!s) return st; \
        if (!check_vrs(s, #name, kind, setting, vr, n, v)) return fmi2Error; \
        if (n == 0) return fmi2OK; \
        if (direct_io(s, #name, kind, setting, vr, n, (void *)v, &st)) return st; \
        return leave(s, CALL(name, s->inner, vr, n, v)); \
    }
GETSET(fmi2GetReal, fmi2Real, 'R', 0, GETTABLE)
GETSET(fmi2GetInteger, fmi2Integer, 'I', 0, GETTABLE)
GETSET(fmi2GetBoolean, fmi2Boolean, 'B', 0, GETTABLE)
GETSET(fmi2GetString, fmi2String, 'S', 0, GETTABLE)
GETSET(fmi2SetReal, const fmi2Real, 'R', 1, SETTABLE)
GETSET(fmi2SetInteger, const fmi2Integer, 'I', 1, SETTABLE)
GETSET(fmi2SetBoolean, const fmi2Boolean, 'B', 1, SETTABLE)
GETSET(fmi2SetString, const fmi2String, 'S', 1, SETTABLE)

EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h, fmi2Boolean noSetPrior) {
    fmi2Status st;
    Shim *s = enter(c, "fmi2DoStep", IN_(ST_STEPPING), &st);
    if (!s) return st;
    /* both within a relative 1e-9: C hosts and nanosecond grids pass steps that differ
     * from the declared one in the last digits (0.04999999999999999) */
    if (!(fabs(h - layer.step) <= REL_TOL * layer.step))
        return fail(s, "fmi2DoStep at t = %.17g s: communication step %.17g s refused: %s steps at a "
                    "fixed %.17g s (canHandleVariableCommunicationStepSize=false)", t, h, layer.model,
                    layer.step);
    if (!isnan(s->next_time) && !(fabs(t - s->next_time) <= REL_TOL * fmax(fabs(s->next_time), layer.step)))
        return fail(s, "fmi2DoStep: current time %.17g s is not the end of the last step, %.17g s (%s)", t,
                    s->next_time, t < s->next_time ? "time goes backwards" : "a step was skipped");
    if (!direct_step(s, t, h, &st))
        st = leave(s, ((fmi2Status(*)(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean))p_fmi2DoStep)(
                          s->inner, t, h, noSetPrior));
    if (st <= fmi2Warning) s->next_time = t + h;
    return st;
}

EXPORT fmi2Status fmi2CancelStep(fmi2Component c) {
    fmi2Status st;
    Shim *s = enter(c, "fmi2CancelStep", IN_(ST_STEPPING), &st);
    if (!s) return st;
    return fail(s, "fmi2CancelStep: this FMU never steps asynchronously; there is no step to cancel");
}

/* ---- FMU states ------------------------------------------------------------ */

#define STATEFUL ANY_LIVE

static SavedState *find_state(Shim *s, fmi2FMUstate st) {
    for (size_t i = 0; i < s->n_states; i++)
        if (st && s->states[i].inner == st) return &s->states[i];
    return NULL;
}

static fmi2Status keep_state(Shim *s, fmi2FMUstate inner, double next_time, fmi2FMUstate *out) {
    if (s->n_states == s->cap_states) {
        size_t cap = s->cap_states ? 2 * s->cap_states : 4;
        SavedState *grown = realloc(s->states, cap * sizeof(SavedState));
        if (!grown) {
            CALL(fmi2FreeFMUstate, s->inner, &inner);
            return fail(s, "fmi2GetFMUstate: out of memory");
        }
        s->states = grown;
        s->cap_states = cap;
    }
    s->states[s->n_states++] = (SavedState){inner, next_time};
    *out = inner;
    return fmi2OK;
}

static void drop_state(Shim *s, SavedState *saved) {
    fmi2FMUstate inner = saved->inner;
    *saved = s->states[--s->n_states];
    CALL(fmi2FreeFMUstate, s->inner, &inner);
}

EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *out) {
    fmi2Status st;
    Shim *s = enter(c, "fmi2GetFMUstate", STATEFUL, &st);
    if (!s) return st;
    if (!out) return fail(s, "fmi2GetFMUstate: NULL state pointer");
    SavedState *old = find_state(s, *out);
    if (old) drop_state(s, old); /* FMI: a state passed in is updated, i.e. replaced */
    fmi2FMUstate inner = NULL;
    st = leave(s, CALL(fmi2GetFMUstate, s->inner, &inner));
    if (st > fmi2Warning) {
        if (inner && !s->inner_broken) CALL(fmi2FreeFMUstate, s->inner, &inner);
        return st;
    }
    return keep_state(s, inner, s->state == ST_STEPPING ? s->next_time : s->start_time, out);
}

EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate state) {
    fmi2Status st;
    Shim *s = enter(c, "fmi2SetFMUstate", STATEFUL, &st);
    if (!s) return st;
    SavedState *saved = find_state(s, state);
    if (!saved) return fail(s, "fmi2SetFMUstate: %p is not a live FMU state of this instance", state);
    st = leave(s, CALL(fmi2SetFMUstate, s->inner, state));
    if (st <= fmi2Warning) s->next_time = saved->next_time;
    return st;
}

EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *state) {
    fmi2Status st;
    Shim *s = enter(c, "fmi2FreeFMUstate", STATEFUL, &st);
    if (!s) return st;
    if (!state || !*state) return fmi2OK;
    SavedState *saved = find_state(s, *state);
    if (!saved) {
        shim_log(s, fmi2Warning, "fmi2FreeFMUstate: %p is not a live FMU state of this instance "
                 "(freed twice?): ignored", *state);
        return fmi2Warning;
    }
    drop_state(s, saved);
    *state = NULL;
    return fmi2OK;
}

EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate state, size_t *size) {
    fmi2Status st;
    Shim *s = enter(c, "fmi2SerializedFMUstateSize", STATEFUL, &st);
    if (!s) return st;
    if (!find_state(s, state) || !size)
        return fail(s, "fmi2SerializedFMUstateSize: %p is not a live FMU state of this instance", state);
    return leave(s, CALL(fmi2SerializedFMUstateSize, s->inner, state, size));
}

EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate state, fmi2Byte b[], size_t size) {
    fmi2Status st;
    Shim *s = enter(c, "fmi2SerializeFMUstate", STATEFUL, &st);
    if (!s) return st;
    if (!find_state(s, state) || !b)
        return fail(s, "fmi2SerializeFMUstate: %p is not a live FMU state of this instance", state);
    size_t needed = 0;
    st = leave(s, CALL(fmi2SerializedFMUstateSize, s->inner, state, &needed));
    if (st > fmi2Warning) return st;
    if (size < needed)
        return fail(s, "fmi2SerializeFMUstate: buffer of %zu bytes, the state needs %zu", size, needed);
    return leave(s, CALL(fmi2SerializeFMUstate, s->inner, state, b, needed));
}

static uint32_t crc32(const unsigned char *p, size_t n) {
    uint32_t c = 0xFFFFFFFFu;
    while (n--) {
        c ^= *p++;
        for (int k = 0; k < 8; k++) c = (c >> 1) ^ (0xEDB88320u & -(c & 1u));
    }
    return ~c;
}

static uint64_t le(const unsigned char *p, int n) {
    uint64_t v = 0;
    for (int i = n - 1; i >= 0; i--) v = (v << 8) | p[i];
    return v;
}

/* The header of a serialised state (state_codec.py), checked before Python sees it. */
static int check_state_header(Shim *s, const unsigned char *b, size_t size) {
    const char *call = "fmi2DeSerializeFMUstate";
    size_t pos = STATE_MAGIC_LEN;
    if (size < pos + 6 || memcmp(b, STATE_MAGIC, STATE_MAGIC_LEN) != 0)
        return fail(s, "%s: state refused: %zu bytes that are not a steepland FMU state (bad magic: "
                    "pickled or foreign data?)", call, size), 0;
    uint32_t version = (uint32_t)le(b + pos, 4);
    if (version != STATE_FORMAT)
        return fail(s, "%s: state refused: format version %u, this FMU reads version %u", call, version,
                    STATE_FORMAT), 0;
    size_t n_id = (size_t)le(b + pos + 4, 2);
    pos += 6;
    if (size < pos + n_id + 2) return fail(s, "%s: state refused: truncated header", call), 0;
    if (n_id != strlen(layer.model) || memcmp(b + pos, layer.model, n_id) != 0)
        return fail(s, "%s: state refused: a state of FMU '%.*s', not of %s", call, (int)(n_id > 200 ? 200 : n_id),
                    b + pos, layer.model), 0;
    pos += n_id;
    size_t n_guid = (size_t)le(b + pos, 2);
    pos += 2;
    if (size < pos + n_guid + 12) return fail(s, "%s: state refused: truncated header", call), 0;
    if (n_guid != strlen(layer.guid) || memcmp(b + pos, layer.guid, n_guid) != 0)
        return fail(s, "%s: state refused: GUID '%.*s' is not this FMU's %s (another build)", call,
                    (int)(n_guid > 100 ? 100 : n_guid), b + pos, layer.guid), 0;
    pos += n_guid;
    uint64_t payload = le(b + pos, 8);
    uint32_t crc = (uint32_t)le(b + pos + 8, 4);
    pos += 12;
    if (payload != size - pos)
        return fail(s, "%s: state refused: payload of %zu bytes, its header says %llu (%s)", call, size - pos,
                    (unsigned long long)payload, payload > size - pos ? "truncated" : "trailing data"), 0;
    if (crc32(b + pos, size - pos) != crc)
        return fail(s, "%s: state refused: payload does not match its CRC-32 (corrupt)", call), 0;
    return 1;
}

EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t size, fmi2FMUstate *out) {
    fmi2Status st;
    Shim *s = enter(c, "fmi2DeSerializeFMUstate", STATEFUL, &st);
    if (!s) return st;
    if (!b || !out) return fail(s, "fmi2DeSerializeFMUstate: NULL bytes or state pointer");
    if (!check_state_header(s, (const unsigned char *)b, size)) return fmi2Error;
    fmi2FMUstate inner = NULL;
    st = leave(s, CALL(fmi2DeSerializeFMUstate, s->inner, b, size, &inner));
    if (st > fmi2Warning) return st;
    /* the Python decoder never raises; it marks a refused payload, and this read logs why */
    fmi2ValueReference vr = STEEPLAND_ERROR_VR;
    fmi2Boolean refused = 0;
    st = leave(s, CALL(fmi2GetBoolean, s->inner, &vr, (size_t)1, &refused));
    if (st > fmi2Warning || refused) {
        CALL(fmi2FreeFMUstate, s->inner, &inner);
        if (st <= fmi2Warning) st = fail(s, "fmi2DeSerializeFMUstate: state refused (%s)", s->reason);
        return st;
    }
    return keep_state(s, inner, NAN, out); /* its time is unknown: the next doStep sets it */
}

/* ---- what this FMU does not provide ------------------------------------------ */

#define UNSUPPORTED(call, what) \
    { \
        fmi2Status st; \
        Shim *s = enter(c, call, ANY_LIVE, &st); \
        if (!s) return st; \
        return fail(s, call ": " what); \
    }

EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[], size_t nu,
                                               const fmi2ValueReference z[], size_t nz, const fmi2Real dv[],
                                               fmi2Real dz[])
    UNSUPPORTED("fmi2GetDirectionalDerivative", "not provided (providesDirectionalDerivative=false)")
EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                              const fmi2Integer order[], const fmi2Real v[])
    UNSUPPORTED("fmi2SetRealInputDerivatives", "not provided (canInterpolateInputs=false)")
EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                                               const fmi2Integer order[], fmi2Real v[])
    UNSUPPORTED("fmi2GetRealOutputDerivatives", "not provided (maxOutputDerivativeOrder=0)")

/* No step ever runs asynchronously: the statuses FMI defines for that are answered
 * from the shim's own record, the rest are "not available" (fmi2Discard). */
#define STATUS_GETTER(name, T, kind_ok, value) \
    EXPORT fmi2Status name(fmi2Component c, const fmi2StatusKind k, T *v) { \
        fmi2Status st; \
        Shim *s = enter(c, #name, IN_(ST_STEPPING) | IN_(ST_TERMINATED), &st); \
        if (!s) return st; \
        if (!v) return fail(s, #name ": NULL value pointer"); \
        if (!(kind_ok)) return fmi2Discard; \
        *v = value; \
        return fmi2OK; \
    }
STATUS_GETTER(fmi2GetStatus, fmi2Status, k == 0 /* fmi2DoStepStatus */, fmi2OK)
STATUS_GETTER(fmi2GetRealStatus, fmi2Real, k == 2 /* fmi2LastSuccessfulTime */, s->next_time)
STATUS_GETTER(fmi2GetIntegerStatus, fmi2Integer, 0, 0)
STATUS_GETTER(fmi2GetBooleanStatus, fmi2Boolean, k == 3 /* fmi2Terminated */, 0)
STATUS_GETTER(fmi2GetStringStatus, fmi2String, 0, "")
