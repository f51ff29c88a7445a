/* evtolsim plugin ABI — the one stable C seam between the engine and its plugins.
 *
 * A plugin shared object exports exactly one symbol, `evtol_plugin_entry`, which returns a list of
 * plugin descriptors. No C++ type crosses this boundary, so a plugin built by another compiler or
 * standard library still loads. Rules:
 *   - Every struct starts with `struct_size` and only ever grows at its end (minor version bump).
 *   - The engine refuses a plugin whose ABI major differs from its own; a newer minor is accepted,
 *     and fields past the struct_size the other side declared are never read.
 *   - All memory passed in is owned by the caller and valid only during the call, unless stated.
 *   - Callbacks never throw: they return a status and write a message into (err, err_capacity).
 * Units: SI throughout. Frames: world = right-handed, z up, x along the route's forward direction;
 * body = x forward, y left, z up. Quaternions are (w, x, y, z) rotating body vectors into world.
 */
#ifndef EVTOL_PLUGIN_ABI_H
#define EVTOL_PLUGIN_ABI_H

#include <stddef.h>
#include <stdint.h>

#define EVTOL_ABI_MAJOR 1u
#define EVTOL_ABI_MINOR 0u
#define EVTOL_PLUGIN_ENTRY_SYMBOL "evtol_plugin_entry"

#if defined(_WIN32)
#define EVTOL_PLUGIN_EXPORT __declspec(dllexport)
#else
#define EVTOL_PLUGIN_EXPORT __attribute__((visibility("default")))
#endif

#ifdef __cplusplus
extern "C" {
#endif

typedef enum evtol_status {
  EVTOL_OK = 0,
  EVTOL_ERR_CONFIG = 1,  /* bad parameters or inputs: the user can fix it */
  EVTOL_ERR_RUNTIME = 2  /* failure while running */
} evtol_status;

typedef enum evtol_plugin_kind {
  EVTOL_KIND_CONTROLLER = 1,
  EVTOL_KIND_METRIC = 2
} evtol_plugin_kind;

typedef enum evtol_log_level {
  EVTOL_LOG_DEBUG = 1,
  EVTOL_LOG_INFO = 2,
  EVTOL_LOG_WARN = 3,
  EVTOL_LOG_ERROR = 4
} evtol_log_level;

/* Services the host hands to every instance; log lines go to the engine's spdlog sinks. */
typedef struct evtol_host {
  uint32_t struct_size;
  uint32_t abi_major, abi_minor;
  void* ctx;
  void (*log)(void* ctx, evtol_log_level level, const char* plugin_name, const char* message);
} evtol_host;

/* ------------------------------------------------------------------ parameter schema */
typedef enum evtol_param_type {
  EVTOL_PARAM_REAL = 1,   /* double */
  EVTOL_PARAM_INT = 2,    /* int64 */
  EVTOL_PARAM_BOOL = 3,   /* 0/1 */
  EVTOL_PARAM_STRING = 4, /* UTF-8 text; `choices` may restrict it */
  EVTOL_PARAM_VEC3 = 5,   /* three doubles */
  EVTOL_PARAM_REAL_LIST = 6 /* list of doubles of any length */
} evtol_param_type;

/* One parameter a plugin accepts. The engine validates the scenario's YAML against it (type,
 * range, required, choices) with file:line:col errors before calling create(). */
typedef struct evtol_param_spec {
  uint32_t struct_size;
  const char* key;          /* snake_case, unit-suffixed where useful: "lookahead_m" */
  evtol_param_type type;
  const char* unit;         /* SI unit text ("m", "s", "rad", "m/s^2", "1/s", "" if none) */
  const char* doc;          /* one line for `evtolsim plugins` and generated docs */
  int required;             /* 1: must be given (no default) */
  int has_min, has_max;     /* range applies to REAL, INT, each VEC3/REAL_LIST component */
  double min, max;
  double default_real;      /* REAL, INT (integral value), BOOL (0/1) */
  double default_vec3[3];   /* VEC3 */
  const char* default_string;   /* STRING */
  const char* const* choices;   /* STRING: NULL-terminated allowed values, or NULL */
} evtol_param_spec;

/* A validated value, in schema order. For optional parameters not given, is_set = 0 and the
 * default is filled in. */
typedef struct evtol_param_value {
  uint32_t struct_size;
  evtol_param_type type;
  int is_set;
  double real;
  int64_t integer;
  int boolean;
  const char* string;
  double vec3[3];
  const double* list;
  size_t list_length;
} evtol_param_value;

typedef struct evtol_params {
  uint32_t struct_size;
  size_t count; /* == descriptor's param_count */
  const evtol_param_value* values;
} evtol_params;

/* ------------------------------------------------------------------ vehicle */
typedef struct evtol_rotor_info {
  uint32_t struct_size;
  const char* name;
  double position_body_m[3];   /* hub position relative to the body origin */
  double axis_body[3];         /* unit thrust direction in the body frame */
  int spin_direction;          /* +1: rotor angular velocity along +axis (reaction torque -axis); -1 opposite */
  double diameter_m;
  int blade_count;
  double thrust_coeff_N_s2;    /* A in T = A ω² */
  double torque_coeff_N_m_s2;  /* B in Q = B ω² */
  double inertia_kg_m2;        /* rotor polar moment of inertia */
  double motor_time_constant_s;
  double omega_min_rad_s, omega_max_rad_s, omega_hover_rad_s;
  int coaxial_partner;         /* index of the other rotor of a coaxial pair, or -1 */
} evtol_rotor_info;

typedef struct evtol_vehicle_info {
  uint32_t struct_size;
  const char* name;
  double mass_kg;
  double inertia_body_kg_m2[9];  /* row-major, about the centre of gravity */
  double cg_body_m[3];
  int passengers;
  double reference_area_m2;
  double reference_length_m;
  double gravity_m_s2;           /* magnitude, world -z */
  size_t rotor_count;
  const evtol_rotor_info* rotors;
} evtol_vehicle_info;

/* ------------------------------------------------------------------ controller */
typedef struct evtol_state {
  uint32_t struct_size;
  double time_s;
  double pos_world_m[3];           /* centre of gravity */
  double vel_world_m_s[3];
  double acc_world_m_s2[3];        /* last step's kinematic acceleration */
  double quat_world_from_body[4];  /* w, x, y, z */
  double omega_body_rad_s[3];
  size_t rotor_count;
  const double* rotor_omega_rad_s; /* actual rotor speeds (magnitudes) */
} evtol_state;

typedef struct evtol_route_view {
  uint32_t struct_size;
  size_t waypoint_count;
  const double* waypoints_world_m;   /* 3 * waypoint_count */
  const double* speed_hint_m_s;      /* per segment ending at waypoint i (i >= 1); NaN: none */
  const char* const* segment_names;  /* name of the phase flown towards waypoint i; [0] unused */
  double switch_threshold_m;         /* waypoint switch radius (paper: 0.3 m) */
} evtol_route_view;

typedef enum evtol_command_mode {
  EVTOL_CMD_WRENCH = 1,      /* collective thrust + body moments, allocated by the engine's mixer */
  EVTOL_CMD_ROTOR_SPEEDS = 2 /* per-rotor speed commands, bypassing the mixer */
} evtol_command_mode;

/* What a controller returns each control step. The engine fills struct_size, rotor_count and the
 * rotor buffer pointer before the call. */
typedef struct evtol_command {
  uint32_t struct_size;
  evtol_command_mode mode;
  double thrust_N;                 /* WRENCH: total thrust along the mean rotor axis */
  double moment_body_N_m[3];       /* WRENCH: roll, pitch, yaw moments about body x, y, z */
  size_t rotor_count;
  double* rotor_omega_cmd_rad_s;   /* ROTOR_SPEEDS: host-owned buffer of rotor_count */
  /* telemetry the engine records */
  double target_world_m[3];        /* look-ahead point */
  double accel_target_world_m_s2[3];
  double attitude_target_rpy_rad[3];
  int active_waypoint;             /* index of the waypoint being flown to */
  int route_complete;              /* 1 once the last waypoint is reached */
} evtol_command;

typedef struct evtol_controller_vtable {
  uint32_t struct_size;
  /* Called once before the first update, and on restart. */
  evtol_status (*reset)(void* self, const evtol_state* initial, const evtol_route_view* route,
                        char* err, size_t err_capacity);
  /* One control step of length dt_s. */
  evtol_status (*update)(void* self, const evtol_state* state, const evtol_route_view* route,
                         double dt_s, evtol_command* out, char* err, size_t err_capacity);
  /* Checkpoints: serialise internal state into buf (size in *written; if capacity is too small,
   * return EVTOL_ERR_RUNTIME with *written = needed size). May be NULL if stateless. */
  evtol_status (*save_state)(void* self, void* buf, size_t capacity, size_t* written, char* err,
                             size_t err_capacity);
  evtol_status (*restore_state)(void* self, const void* buf, size_t size, char* err,
                                size_t err_capacity);
} evtol_controller_vtable;

/* ------------------------------------------------------------------ metric evaluator */
/* A recorded time series, column-major. Phases come from the `phase` column or the run summary. */
typedef struct evtol_series_view {
  uint32_t struct_size;
  size_t row_count;
  size_t column_count;
  const char* const* column_names;
  const double* const* columns;     /* columns[c][row] */
  size_t phase_count;
  const char* const* phase_names;
  const double* phase_t_start_s;
  const double* phase_t_end_s;
} evtol_series_view;

/* Where an evaluator writes its result: a JSON-like tree addressed by paths such as
 * "overall.a_wx_m_s2" or "phases[1].name", plus curves for plots. The engine's report writer
 * formats every result the same way; evaluators never write files. */
typedef struct evtol_result_sink {
  uint32_t struct_size;
  void* ctx;
  void (*number)(void* ctx, const char* path, double value, const char* unit);
  void (*text)(void* ctx, const char* path, const char* value);
  /* One curve of a plot: plot_id groups curves into one figure. */
  void (*curve)(void* ctx, const char* plot_id, const char* plot_title, const char* curve_label,
                const char* x_label, const char* y_label, size_t n, const double* x,
                const double* y, int log_x, int log_y);
  /* One row of a table for report.md: table_id groups rows; cells are text. */
  void (*table_row)(void* ctx, const char* table_id, const char* table_title, size_t n_cells,
                    const char* const* header, const char* const* cells);
} evtol_result_sink;

typedef struct evtol_metric_vtable {
  uint32_t struct_size;
  /* Columns this evaluator needs (NULL-terminated); checked by the engine before evaluate(). */
  const char* const* required_columns;
  evtol_status (*evaluate)(void* self, const evtol_series_view* series,
                           const evtol_vehicle_info* vehicle /* may be NULL */,
                           const evtol_result_sink* sink, char* err, size_t err_capacity);
} evtol_metric_vtable;

/* ------------------------------------------------------------------ descriptors */
typedef struct evtol_plugin_descriptor {
  uint32_t struct_size;
  uint32_t abi_major, abi_minor;  /* as compiled into the plugin */
  evtol_plugin_kind kind;
  const char* name;               /* registry key = scenario `type:` */
  const char* version;            /* the plugin's own version */
  const char* description;
  size_t param_count;
  const evtol_param_spec* params;
  /* Creates an instance. vehicle may be NULL for metric evaluators. Returns NULL and writes err
   * on failure. */
  void* (*create)(const evtol_host* host, const evtol_vehicle_info* vehicle,
                  const evtol_params* params, char* err, size_t err_capacity);
  void (*destroy)(void* self);
  const void* vtable;             /* evtol_controller_vtable* or evtol_metric_vtable* */
} evtol_plugin_descriptor;

typedef struct evtol_plugin_list {
  uint32_t struct_size;
  uint32_t abi_major, abi_minor;
  size_t count;
  const evtol_plugin_descriptor* const* plugins;
} evtol_plugin_list;

/* The one exported symbol. Returns NULL if the plugin cannot serve this host's ABI major. */
typedef const evtol_plugin_list* (*evtol_plugin_entry_fn)(uint32_t host_abi_major,
                                                          uint32_t host_abi_minor);

#ifdef __cplusplus
}
#endif

#endif /* EVTOL_PLUGIN_ABI_H */
