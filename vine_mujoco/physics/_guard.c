/* MuJoCo errors inside vine_mujoco's compiled settle become a status, not a process exit.
 *
 * MuJoCo reports an error (mju_error) to its log handler, which must not return: the
 * default one prints the message and calls exit(). The Python bindings wrap every call
 * in a setjmp and install, for the calling thread only, a handler that longjmps back to
 * it (MuJoCo's private _mjPRIVATE_setTlsLogHandler), then raise mujoco.FatalError. The
 * settle loop of vine_mujoco.physics.settle_loop is compiled with numba, which cannot setjmp,
 * so it calls mj_step and mj_kinematics through vine_guarded_call below, which does the
 * same: it returns 0, or 1 after an error (the message is vine_guard_message()).
 *
 * This is an ordinary C library built as a Python extension (so that setuptools builds,
 * names and installs it); vine_mujoco.physics.libmujoco loads it with ctypes and hands
 * it the two handler functions of the libmujoco the bindings loaded (no link-time
 * dependency on MuJoCo, no MuJoCo headers needed to build it). The layout of
 * mjLogMessage is MuJoCo 4.0's; libmujoco.py checks it against MuJoCo's own struct
 * description (vine_guard_layout) before using this library.
 */

#define PY_SSIZE_T_CLEAN
#include <Python.h>

#include <setjmp.h>
#include <stddef.h>
#include <stdio.h>

#if defined(_WIN32)
#define VINE_EXPORT __declspec(dllexport)
#define VINE_THREAD_LOCAL __declspec(thread)
#else
#define VINE_EXPORT __attribute__((visibility("default")))
#define VINE_THREAD_LOCAL __thread
#endif

#define VINE_LOG_ERROR 3 /* mjLOG_ERROR */

/* mjLogMessage of MuJoCo 4.0 (mjtype.h). */
typedef struct {
  int level;
  int topic;
  char subject[1024];
  const char* body;
  const char* func;
  const char* file;
  int line;
  unsigned char timestamp; /* mjtBool (_Bool) */
} vine_log_message;

typedef void (*vine_log_handler)(const vine_log_message*);
typedef vine_log_handler (*vine_set_tls_handler)(vine_log_handler);
typedef vine_log_handler (*vine_get_global_handler)(void);
typedef void (*vine_mj_function)(const void*, void*);

static vine_set_tls_handler set_tls_handler = NULL;
static vine_get_global_handler get_global_handler = NULL;

static VINE_THREAD_LOCAL jmp_buf jump;
static VINE_THREAD_LOCAL char message[2048];
static VINE_THREAD_LOCAL vine_log_handler forward = NULL;

/* Errors jump back into vine_guarded_call; warnings and info go where they went before. */
static void on_message(const vine_log_message* msg) {
  if (msg->level != VINE_LOG_ERROR) {
    if (forward != NULL) {
      forward(msg);
    }
    return;
  }
  if (msg->func != NULL) {
    snprintf(message, sizeof(message), "%s: %s", msg->func, msg->subject);
  } else {
    snprintf(message, sizeof(message), "%s", msg->subject);
  }
  longjmp(jump, 1);
}

/* Hand over libmujoco's _mjPRIVATE_setTlsLogHandler and _mjPRIVATE_getGlobalLogHandler. */
VINE_EXPORT void vine_guard_init(void* set_tls, void* get_global) {
  set_tls_handler = (vine_set_tls_handler)set_tls;
  get_global_handler = (vine_get_global_handler)get_global;
}

/* Byte offsets of level, subject and func in this file's mjLogMessage, and its size. */
VINE_EXPORT void vine_guard_layout(long long out[4]) {
  out[0] = (long long)offsetof(vine_log_message, level);
  out[1] = (long long)offsetof(vine_log_message, subject);
  out[2] = (long long)offsetof(vine_log_message, func);
  out[3] = (long long)sizeof(vine_log_message);
}

/* fn(m, d) with MuJoCo errors caught: 0, or 1 after an error, 2 if not initialised. */
VINE_EXPORT int vine_guarded_call(void* fn, const void* m, void* d) {
  if (set_tls_handler == NULL || get_global_handler == NULL) {
    snprintf(message, sizeof(message), "vine_mujoco guard: not initialised");
    return 2;
  }
  /* not modified between setjmp and longjmp; volatile all the same */
  vine_log_handler volatile previous = set_tls_handler(on_message);
  vine_log_handler volatile old_forward = forward;
  forward = previous != NULL ? previous : get_global_handler();
  if (setjmp(jump) == 0) {
    ((vine_mj_function)fn)(m, d);
    forward = old_forward;
    set_tls_handler(previous);
    return 0;
  }
  forward = old_forward;
  set_tls_handler(previous);
  return 1;
}

/* The message of this thread's last error (empty before any). */
VINE_EXPORT const char* vine_guard_message(void) { return message; }

/* An importable (empty) module, so that setuptools can build and install this file. */
static struct PyModuleDef guard_module = {
    PyModuleDef_HEAD_INIT,
    "_guard",
    "MuJoCo error guard for vine_mujoco's compiled settle (a C library loaded with ctypes).",
    -1,
    NULL,
};

PyMODINIT_FUNC PyInit__guard(void) { return PyModule_Create(&guard_module); }
