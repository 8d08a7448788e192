/* A ROS 2 user's view of the stack, without ROS 2: Eclipse Cyclone DDS (C API) with the types
 * of the shipped ROS 2 interface package idl/ros2/pkm, translated by `rosidl translate --to
 * idl` and compiled by Cyclone's idlc at build time, under the names a ROS 2 middleware puts on
 * the wire: topic rt/pkm/<name>, type pkm::msg::dds_::<Type>_. It knows nothing of pkm's code,
 * of Fast DDS or of idl/pkm_msgs.idl.
 *
 *   cyclone_ros2_probe DOMAIN READY_FILE OUT_FILE TIMEOUT_S
 *       reads the stack's seven topics and pkm/trajectory, pkm/operator_command (keep all;
 *       reliable where pkm's writers are) and writes one JSON line per sample to OUT_FILE,
 *       {"topic": "<name>", "sample": {...}}: the fields as the .msg files name them, doubles
 *       with %.17g (the text round-trips), enum fields as the name of the .msg constant with
 *       that value. Creates READY_FILE once every one of the seven has delivered a sample.
 *       Runs until SIGINT / SIGTERM (exit 0), or exits 1 after TIMEOUT_S.
 *
 * Default Cyclone settings. */

#include <inttypes.h>
#include <math.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <dds/dds.h>

#include "pkm/msg/ControllerStatus.h"
#include "pkm/msg/DriveCommand.h"
#include "pkm/msg/DriveStatus.h"
#include "pkm/msg/EndEffectorState.h"
#include "pkm/msg/JointState.h"
#include "pkm/msg/OperatorCommand.h"
#include "pkm/msg/SingularityStatus.h"
#include "pkm/msg/SupervisorState.h"
#include "pkm/msg/Trajectory.h"

static volatile sig_atomic_t g_stop = 0;
static void on_signal(int sig) {
  (void)sig;
  g_stop = 1;
}

/* ---- JSON output ---- */

static void key(FILE* o, int* first, const char* name) {
  fprintf(o, "%s\"%s\":", *first ? "" : ",", name);
  *first = 0;
}
static void dbl(FILE* o, double v) {
  if (isfinite(v)) {
    fprintf(o, "%.17g", v);
  } else {
    fputs("null", o); /* as JSON (and pkm echo) has it */
  }
}
static void str(FILE* o, const char* s) {
  fputc('"', o);
  for (; *s; ++s) {
    const unsigned char c = (unsigned char)*s;
    if (c == '"' || c == '\\') {
      fprintf(o, "\\%c", c);
    } else if (c < 0x20) {
      fprintf(o, "\\u%04x", c);
    } else {
      fputc(c, o);
    }
  }
  fputc('"', o);
}
static void f_u64(FILE* o, int* f, const char* n, uint64_t v) {
  key(o, f, n);
  fprintf(o, "%" PRIu64, v);
}
static void f_i64(FILE* o, int* f, const char* n, int64_t v) {
  key(o, f, n);
  fprintf(o, "%" PRId64, v);
}
static void f_u32(FILE* o, int* f, const char* n, uint32_t v) {
  key(o, f, n);
  fprintf(o, "%" PRIu32, v);
}
static void f_i32(FILE* o, int* f, const char* n, int32_t v) {
  key(o, f, n);
  fprintf(o, "%" PRId32, v);
}
static void f_dbl(FILE* o, int* f, const char* n, double v) {
  key(o, f, n);
  dbl(o, v);
}
static void f_bool(FILE* o, int* f, const char* n, bool v) {
  key(o, f, n);
  fputs(v ? "true" : "false", o);
}
static void f_str(FILE* o, int* f, const char* n, const char* v) {
  key(o, f, n);
  str(o, v);
}
static void f_dbls(FILE* o, int* f, const char* n, const dds_sequence_double* s) {
  key(o, f, n);
  fputc('[', o);
  for (uint32_t i = 0; i < s->_length; ++i) {
    if (i) fputc(',', o);
    dbl(o, s->_buffer[i]);
  }
  fputc(']', o);
}
static void f_i32s(FILE* o, int* f, const char* n, const dds_sequence_int32* s) {
  key(o, f, n);
  fputc('[', o);
  for (uint32_t i = 0; i < s->_length; ++i) fprintf(o, "%s%" PRId32, i ? "," : "", s->_buffer[i]);
  fputc(']', o);
}
static void f_u32s(FILE* o, int* f, const char* n, const dds_sequence_uint32* s) {
  key(o, f, n);
  fputc('[', o);
  for (uint32_t i = 0; i < s->_length; ++i) fprintf(o, "%s%" PRIu32, i ? "," : "", s->_buffer[i]);
  fputc(']', o);
}

/* An enum field: the name of the .msg constant with that value (the generated #define,
 * "pkm_msg_X_Constants_NAME", without its prefix), or the bare number if none has it. */
#define CONSTANT(c)                            \
  if (v == (c)) {                              \
    const char* n = strstr(#c, "_Constants_"); \
    return n + strlen("_Constants_");          \
  }
static const char* drive_state_name(uint32_t v) {
  CONSTANT(pkm_msg_JointState_Constants_DRIVE_DISABLED)
  CONSTANT(pkm_msg_JointState_Constants_DRIVE_ENABLED)
  CONSTANT(pkm_msg_JointState_Constants_DRIVE_QUICK_STOP)
  CONSTANT(pkm_msg_JointState_Constants_DRIVE_FAULT)
  return NULL;
}
static const char* status_state_name(uint32_t v) {
  CONSTANT(pkm_msg_DriveStatus_Constants_DRIVE_DISABLED)
  CONSTANT(pkm_msg_DriveStatus_Constants_DRIVE_ENABLED)
  CONSTANT(pkm_msg_DriveStatus_Constants_DRIVE_QUICK_STOP)
  CONSTANT(pkm_msg_DriveStatus_Constants_DRIVE_FAULT)
  return NULL;
}
static const char* supervisor_mode_name(uint32_t v) {
  CONSTANT(pkm_msg_SupervisorState_Constants_MODE_INIT)
  CONSTANT(pkm_msg_SupervisorState_Constants_MODE_READY)
  CONSTANT(pkm_msg_SupervisorState_Constants_MODE_RUNNING)
  CONSTANT(pkm_msg_SupervisorState_Constants_MODE_DEGRADED)
  CONSTANT(pkm_msg_SupervisorState_Constants_MODE_HOLD)
  CONSTANT(pkm_msg_SupervisorState_Constants_MODE_ESTOP)
  CONSTANT(pkm_msg_SupervisorState_Constants_MODE_FAULT)
  return NULL;
}
static const char* controller_mode_name(uint32_t v) {
  CONSTANT(pkm_msg_ControllerStatus_Constants_MODE_INIT)
  CONSTANT(pkm_msg_ControllerStatus_Constants_MODE_READY)
  CONSTANT(pkm_msg_ControllerStatus_Constants_MODE_RUNNING)
  CONSTANT(pkm_msg_ControllerStatus_Constants_MODE_DEGRADED)
  CONSTANT(pkm_msg_ControllerStatus_Constants_MODE_HOLD)
  CONSTANT(pkm_msg_ControllerStatus_Constants_MODE_ESTOP)
  CONSTANT(pkm_msg_ControllerStatus_Constants_MODE_FAULT)
  return NULL;
}
static const char* trajectory_kind_name(uint32_t v) {
  CONSTANT(pkm_msg_Trajectory_Constants_TRAJECTORY_HOLD)
  CONSTANT(pkm_msg_Trajectory_Constants_TRAJECTORY_POINT_TO_POINT)
  CONSTANT(pkm_msg_Trajectory_Constants_TRAJECTORY_CIRCLE)
  CONSTANT(pkm_msg_Trajectory_Constants_TRAJECTORY_WAYPOINTS)
  return NULL;
}
static const char* operator_action_name(uint32_t v) {
  CONSTANT(pkm_msg_OperatorCommand_Constants_OPERATOR_ENABLE)
  CONSTANT(pkm_msg_OperatorCommand_Constants_OPERATOR_DISABLE)
  CONSTANT(pkm_msg_OperatorCommand_Constants_OPERATOR_HOLD)
  CONSTANT(pkm_msg_OperatorCommand_Constants_OPERATOR_ESTOP)
  CONSTANT(pkm_msg_OperatorCommand_Constants_OPERATOR_RESET)
  CONSTANT(pkm_msg_OperatorCommand_Constants_OPERATOR_MARK_FAULTED)
  CONSTANT(pkm_msg_OperatorCommand_Constants_OPERATOR_CLEAR_FAULTED)
  return NULL;
}
#undef CONSTANT

typedef const char* (*enum_name_fn)(uint32_t);
static void enum_value(FILE* o, enum_name_fn name, uint32_t v) {
  const char* n = name(v);
  if (n != NULL) {
    str(o, n);
  } else {
    fprintf(o, "%" PRIu32, v);
  }
}
static void f_enum(FILE* o, int* f, const char* n, enum_name_fn name, uint32_t v) {
  key(o, f, n);
  enum_value(o, name, v);
}
static void f_enums(FILE* o, int* f, const char* n, enum_name_fn name,
                    const dds_sequence_uint32* s) {
  key(o, f, n);
  fputc('[', o);
  for (uint32_t i = 0; i < s->_length; ++i) {
    if (i) fputc(',', o);
    enum_value(o, name, s->_buffer[i]);
  }
  fputc(']', o);
}
static void f_stamp(FILE* o, int* f, const pkm_msg_CycleStamp* s) {
  key(o, f, "stamp");
  int g = 1;
  fputc('{', o);
  f_u64(o, &g, "cycle", s->cycle);
  f_i64(o, &g, "time_ns", s->time_ns);
  fputc('}', o);
}

/* ---- one printer per message ---- */

static void print_joint_state(FILE* o, const void* p) {
  const pkm_msg_JointState* m = p;
  int f = 1;
  f_stamp(o, &f, &m->stamp);
  f_i32s(o, &f, "joint", &m->joint);
  f_dbls(o, &f, "position", &m->position);
  f_dbls(o, &f, "velocity", &m->velocity);
  f_dbls(o, &f, "torque", &m->torque);
  f_enums(o, &f, "drive_state", drive_state_name, &m->drive_state);
}

static void print_ee_state(FILE* o, const void* p) {
  const pkm_msg_EndEffectorState* m = p;
  int f = 1;
  f_stamp(o, &f, &m->stamp);
  f_bool(o, &f, "valid", m->valid);
  f_dbl(o, &f, "x", m->x);
  f_dbl(o, &f, "y", m->y);
  f_dbl(o, &f, "vx", m->vx);
  f_dbl(o, &f, "vy", m->vy);
  f_dbls(o, &f, "theta", &m->theta);
  f_dbls(o, &f, "theta_dot", &m->theta_dot);
  f_dbl(o, &f, "residual", m->residual);
  f_dbl(o, &f, "sigma_min", m->sigma_min);
  f_dbl(o, &f, "condition", m->condition);
  f_u64(o, &f, "rejected_inputs", m->rejected_inputs);
}

static void print_drive_command(FILE* o, const void* p) {
  const pkm_msg_DriveCommand* m = p;
  int f = 1;
  f_stamp(o, &f, &m->stamp);
  f_i32s(o, &f, "joint", &m->joint);
  f_dbls(o, &f, "torque", &m->torque);
}

static void print_drive_status(FILE* o, const void* p) {
  const pkm_msg_DriveStatus* m = p;
  int f = 1;
  f_i64(o, &f, "time_ns", m->time_ns);
  f_u64(o, &f, "cycle", m->cycle);
  f_i32s(o, &f, "joint", &m->joint);
  f_enums(o, &f, "state", status_state_name, &m->state);
  f_u32s(o, &f, "fault_code", &m->fault_code);
  f_bool(o, &f, "watchdog_tripped", m->watchdog_tripped);
  f_u64(o, &f, "rejected_commands", m->rejected_commands);
  f_u64(o, &f, "watchdog_trips", m->watchdog_trips);
  f_u64(o, &f, "cycles", m->cycles);
  f_dbl(o, &f, "latency_p50_us", m->latency_p50_us);
  f_dbl(o, &f, "latency_p99_us", m->latency_p99_us);
  f_dbl(o, &f, "latency_p999_us", m->latency_p999_us);
  f_dbl(o, &f, "latency_max_us", m->latency_max_us);
  f_u64(o, &f, "late_cycles", m->late_cycles);
  f_str(o, &f, "message", m->message);
  f_str(o, &f, "last_rejection", m->last_rejection);
  f_u64(o, &f, "last_rejected_command_cycle", m->last_rejected_command_cycle);
  f_u64(o, &f, "last_rejection_cycle", m->last_rejection_cycle);
  f_u64(o, &f, "last_command_cycle", m->last_command_cycle);
}

static void print_trajectory(FILE* o, const void* p) {
  const pkm_msg_Trajectory* m = p;
  int f = 1;
  f_u32(o, &f, "id", m->id);
  f_enum(o, &f, "kind", trajectory_kind_name, m->kind);
  f_dbl(o, &f, "duration", m->duration);
  f_dbl(o, &f, "center_x", m->center_x);
  f_dbl(o, &f, "center_y", m->center_y);
  f_dbl(o, &f, "radius", m->radius);
  f_dbl(o, &f, "frequency", m->frequency);
  f_dbls(o, &f, "waypoint_x", &m->waypoint_x);
  f_dbls(o, &f, "waypoint_y", &m->waypoint_y);
}

static void print_supervisor_state(FILE* o, const void* p) {
  const pkm_msg_SupervisorState* m = p;
  int f = 1;
  f_i64(o, &f, "time_ns", m->time_ns);
  f_u64(o, &f, "sequence_number", m->sequence_number);
  f_enum(o, &f, "mode", supervisor_mode_name, m->mode);
  f_i32s(o, &f, "active_joints", &m->active_joints);
  f_u32(o, &f, "accepted_trajectory", m->accepted_trajectory);
  f_u32(o, &f, "rejected_trajectory", m->rejected_trajectory);
  f_str(o, &f, "reason", m->reason);
}

static void print_singularity(FILE* o, const void* p) {
  const pkm_msg_SingularityStatus* m = p;
  int f = 1;
  f_stamp(o, &f, &m->stamp);
  f_dbl(o, &f, "sigma_min", m->sigma_min);
  f_dbl(o, &f, "condition", m->condition);
  f_dbl(o, &f, "sigma_warn", m->sigma_warn);
  f_dbl(o, &f, "sigma_hold", m->sigma_hold);
  f_bool(o, &f, "warning", m->warning);
  f_bool(o, &f, "hold", m->hold);
}

static void print_operator_command(FILE* o, const void* p) {
  const pkm_msg_OperatorCommand* m = p;
  int f = 1;
  f_u64(o, &f, "sequence_number", m->sequence_number);
  f_enum(o, &f, "action", operator_action_name, m->action);
  f_i32(o, &f, "joint", m->joint);
}

static void print_controller_status(FILE* o, const void* p) {
  const pkm_msg_ControllerStatus* m = p;
  int f = 1;
  f_stamp(o, &f, &m->stamp);
  f_enum(o, &f, "mode", controller_mode_name, m->mode);
  f_u32(o, &f, "trajectory_id", m->trajectory_id);
  f_dbl(o, &f, "error_x", m->error_x);
  f_dbl(o, &f, "error_y", m->error_y);
  f_dbl(o, &f, "rms_error", m->rms_error);
  f_dbl(o, &f, "max_error", m->max_error);
  f_u64(o, &f, "cycles", m->cycles);
  f_u64(o, &f, "saturated_cycles", m->saturated_cycles);
  f_u64(o, &f, "rejected_inputs", m->rejected_inputs);
}

/* ---- topics ---- */

struct topic {
  const char* name;     /* the pkm name; on the wire rt/pkm/<name> */
  const char* ros_type; /* the ROS 2 type; on the wire pkm::msg::dds_::<ros_type>_ */
  const dds_topic_descriptor_t* generated;
  void (*print)(FILE*, const void*);
  int reliable;                 /* pkm's writer is reliable */
  int from_stack;               /* published by the running stack (READY_FILE waits for it) */
  dds_topic_descriptor_t* desc; /* the generated descriptor under the ROS 2 type name */
  char type_name[96];
  dds_entity_t reader;
  long count;
};

static int fail(const char* what, dds_return_t rc) {
  fprintf(stderr, "cyclone_ros2_probe: %s: %s\n", what, dds_strretcode(rc));
  return 1;
}

int main(int argc, char** argv) {
  if (argc != 5) {
    fprintf(stderr, "usage: cyclone_ros2_probe DOMAIN READY_FILE OUT_FILE TIMEOUT_S\n");
    return 2;
  }
  const dds_domainid_t domain = (dds_domainid_t)atoi(argv[1]);
  const char* ready_file = argv[2];
  const double timeout_s = atof(argv[4]);
#define TOPIC(n_, t_, p_, r_, s_)                                                                \
  {                                                                                              \
    .name = n_, .ros_type = #t_, .generated = &pkm_msg_##t_##_desc, .print = p_, .reliable = r_, \
    .from_stack = s_                                                                             \
  }
  struct topic topics[] = {
      TOPIC("joint_state", JointState, print_joint_state, 0, 1),
      TOPIC("ee_state", EndEffectorState, print_ee_state, 0, 1),
      TOPIC("drive_command", DriveCommand, print_drive_command, 0, 1),
      TOPIC("drive_status", DriveStatus, print_drive_status, 1, 1),
      TOPIC("supervisor_state", SupervisorState, print_supervisor_state, 1, 1),
      TOPIC("singularity", SingularityStatus, print_singularity, 0, 1),
      TOPIC("controller_status", ControllerStatus, print_controller_status, 0, 1),
      TOPIC("trajectory", Trajectory, print_trajectory, 1, 0),
      TOPIC("operator_command", OperatorCommand, print_operator_command, 1, 0),
  };
#undef TOPIC
  const size_t n = sizeof topics / sizeof topics[0];
  FILE* out = fopen(argv[3], "w");
  if (out == NULL) {
    fprintf(stderr, "cyclone_ros2_probe: %s: cannot write\n", argv[3]);
    return 1;
  }
  signal(SIGINT, on_signal);
  signal(SIGTERM, on_signal);
  const dds_entity_t pp = dds_create_participant(domain, NULL, NULL);
  if (pp < 0) return fail("create participant", pp);
  const dds_entity_t ws = dds_create_waitset(pp);
  for (size_t i = 0; i < n; ++i) {
    struct topic* t = &topics[i];
    /* What rmw_cyclonedds does for a ROS 2 type: the generated type under the ROS 2 name. */
    t->desc = malloc(sizeof *t->desc);
    if (t->desc == NULL) return fail("malloc", DDS_RETCODE_OUT_OF_RESOURCES);
    memcpy(t->desc, t->generated, sizeof *t->desc);
    snprintf(t->type_name, sizeof t->type_name, "pkm::msg::dds_::%s_", t->ros_type);
    t->desc->m_typename = t->type_name;
    char wire[96];
    snprintf(wire, sizeof wire, "rt/pkm/%s", t->name);
    const dds_entity_t tp = dds_create_topic(pp, t->desc, wire, NULL, NULL);
    if (tp < 0) return fail(wire, tp);
    dds_qos_t* qos = dds_create_qos();
    dds_qset_reliability(qos, t->reliable ? DDS_RELIABILITY_RELIABLE : DDS_RELIABILITY_BEST_EFFORT,
                         DDS_SECS(1));
    dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
    t->reader = dds_create_reader(pp, tp, qos, NULL);
    dds_delete_qos(qos);
    if (t->reader < 0) return fail(wire, t->reader);
    dds_set_status_mask(t->reader, DDS_DATA_AVAILABLE_STATUS);
    dds_waitset_attach(ws, t->reader, (dds_attach_t)i);
  }
  const dds_time_t deadline = dds_time() + (dds_duration_t)(timeout_s * 1e9);
  int ready = 0;
  while (!g_stop && dds_time() < deadline) {
    /* Short waits, so that a signal is seen within 100 ms. */
    dds_waitset_wait(ws, NULL, 0, DDS_MSECS(100));
    for (size_t i = 0; i < n; ++i) {
      void* samples[64] = {NULL};
      dds_sample_info_t infos[64];
      const dds_return_t got = dds_take(topics[i].reader, samples, infos, 64, 64);
      for (dds_return_t k = 0; k < got; ++k) {
        if (!infos[k].valid_data) continue;
        fprintf(out, "{\"topic\":\"%s\",\"sample\":{", topics[i].name);
        topics[i].print(out, samples[k]);
        fputs("}}\n", out);
        ++topics[i].count;
      }
      if (got > 0) dds_return_loan(topics[i].reader, samples, got);
    }
    if (!ready) {
      ready = 1;
      for (size_t i = 0; i < n; ++i)
        if (topics[i].from_stack && topics[i].count == 0) ready = 0;
      if (ready) {
        fflush(out);
        FILE* r = fopen(ready_file, "w");
        if (r != NULL) {
          fputs("ready\n", r);
          fclose(r);
        }
      }
    }
  }
  fclose(out);
  dds_delete(pp);
  for (size_t i = 0; i < n; ++i) free(topics[i].desc);
  if (g_stop) return 0;
  fprintf(stderr, "cyclone_ros2_probe: no signal within %.0f s; samples:", timeout_s);
  for (size_t i = 0; i < n; ++i) fprintf(stderr, " %s %ld", topics[i].name, topics[i].count);
  fputc('\n', stderr);
  return 1;
}
