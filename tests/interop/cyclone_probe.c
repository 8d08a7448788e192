/* A user of another DDS vendor: Eclipse Cyclone DDS (C API), with the types compiled by
 * Cyclone's idlc from the shipped idl/pkm_msgs.idl at build time. It knows nothing of pkm's
 * code or of Fast DDS.
 *
 *   cyclone_probe sub DOMAIN MIN TIMEOUT_S OUT_FILE
 *       reads every cyclic pkm topic (best effort, keep all) and writes one line per sample to
 *       OUT_FILE: "<topic> <field>=<value> ..." (doubles with %.17g, so the text round-trips).
 *       Exit 0 once every topic has MIN samples; exit 1 on timeout, naming the silent topics.
 *   cyclone_probe pub DOMAIN ACTION SEQUENCE READERS TIMEOUT_S
 *       writes one pkm/operator_command (ACTION: the OperatorAction number) once READERS readers
 *       are matched, and waits for their acknowledgements. Exit 1 naming what did not happen.
 *
 * Default Cyclone settings, except what the test sets through CYCLONEDDS_URI. */

#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <dds/dds.h>

#include "pkm_msgs.h"

typedef void (*print_fn)(FILE* out, const void* sample);

static void print_doubles(FILE* out, const char* name, const dds_sequence_double* s) {
  fprintf(out, " %s=", name);
  for (uint32_t i = 0; i < s->_length; ++i) fprintf(out, "%s%.17g", i ? "," : "", s->_buffer[i]);
}

static void print_longs(FILE* out, const char* name, const dds_sequence_long* s) {
  fprintf(out, " %s=", name);
  for (uint32_t i = 0; i < s->_length; ++i) fprintf(out, "%s%" PRId32, i ? "," : "", s->_buffer[i]);
}

static void print_stamp(FILE* out, const pkm_msg_CycleStamp* s) {
  fprintf(out, " cycle=%" PRIu64 " time_ns=%" PRId64, s->cycle, s->time_ns);
}

static void print_joint_state(FILE* out, const void* p) {
  const pkm_msg_JointState* m = p;
  print_stamp(out, &m->stamp);
  print_longs(out, "joint", &m->joint);
  print_doubles(out, "position", &m->position);
  print_doubles(out, "velocity", &m->velocity);
  print_doubles(out, "torque", &m->torque);
  fprintf(out, " drive_state=");
  for (uint32_t i = 0; i < m->drive_state._length; ++i)
    fprintf(out, "%s%d", i ? "," : "", (int)m->drive_state._buffer[i]);
}

static void print_ee_state(FILE* out, const void* p) {
  const pkm_msg_EndEffectorState* m = p;
  print_stamp(out, &m->stamp);
  fprintf(out, " valid=%d x=%.17g y=%.17g vx=%.17g vy=%.17g", (int)m->valid, m->x, m->y, m->vx,
          m->vy);
  print_doubles(out, "theta", &m->theta);
  print_doubles(out, "theta_dot", &m->theta_dot);
  fprintf(out, " residual=%.17g sigma_min=%.17g condition=%.17g rejected_inputs=%" PRIu64,
          m->residual, m->sigma_min, m->condition, m->rejected_inputs);
}

static void print_drive_command(FILE* out, const void* p) {
  const pkm_msg_DriveCommand* m = p;
  print_stamp(out, &m->stamp);
  print_longs(out, "joint", &m->joint);
  print_doubles(out, "torque", &m->torque);
}

static void print_drive_status(FILE* out, const void* p) {
  const pkm_msg_DriveStatus* m = p;
  fprintf(out,
          " time_ns=%" PRId64 " cycle=%" PRIu64 " cycles=%" PRIu64 " late_cycles=%" PRIu64
          " watchdog_tripped=%d",
          m->time_ns, m->cycle, m->cycles, m->late_cycles, (int)m->watchdog_tripped);
  print_longs(out, "joint", &m->joint);
}

static void print_supervisor_state(FILE* out, const void* p) {
  const pkm_msg_SupervisorState* m = p;
  fprintf(out, " sequence_number=%" PRIu64 " mode=%d", m->sequence_number, (int)m->mode);
  print_longs(out, "active_joints", &m->active_joints);
}

static void print_singularity(FILE* out, const void* p) {
  const pkm_msg_SingularityStatus* m = p;
  print_stamp(out, &m->stamp);
  fprintf(out, " sigma_min=%.17g condition=%.17g warning=%d hold=%d", m->sigma_min, m->condition,
          (int)m->warning, (int)m->hold);
}

static void print_controller_status(FILE* out, const void* p) {
  const pkm_msg_ControllerStatus* m = p;
  print_stamp(out, &m->stamp);
  fprintf(out, " mode=%d trajectory_id=%" PRIu32 " cycles=%" PRIu64, (int)m->mode, m->trajectory_id,
          m->cycles);
}

struct cyclic_topic {
  const char* name;
  const dds_topic_descriptor_t* type;
  print_fn print;
  dds_entity_t reader;
  long count;
};

static int fail(const char* what, dds_return_t rc) {
  fprintf(stderr, "cyclone_probe: %s: %s\n", what, dds_strretcode(rc));
  return 1;
}

static int subscribe(dds_domainid_t domain, long min, double timeout_s, const char* out_file) {
  struct cyclic_topic topics[] = {
      {"pkm/joint_state", &pkm_msg_JointState_desc, print_joint_state, 0, 0},
      {"pkm/ee_state", &pkm_msg_EndEffectorState_desc, print_ee_state, 0, 0},
      {"pkm/drive_command", &pkm_msg_DriveCommand_desc, print_drive_command, 0, 0},
      {"pkm/drive_status", &pkm_msg_DriveStatus_desc, print_drive_status, 0, 0},
      {"pkm/supervisor_state", &pkm_msg_SupervisorState_desc, print_supervisor_state, 0, 0},
      {"pkm/singularity", &pkm_msg_SingularityStatus_desc, print_singularity, 0, 0},
      {"pkm/controller_status", &pkm_msg_ControllerStatus_desc, print_controller_status, 0, 0},
  };
  const size_t n = sizeof topics / sizeof topics[0];
  FILE* out = fopen(out_file, "w");
  if (out == NULL) {
    fprintf(stderr, "cyclone_probe: %s: cannot write\n", out_file);
    return 1;
  }
  const dds_entity_t pp = dds_create_participant(domain, NULL, NULL);
  if (pp < 0) return fail("create participant", pp);
  const dds_entity_t ws = dds_create_waitset(pp);
  /* Best effort matches every pkm writer (reliable or not); keep-all so that no sample of a
   * burst is overwritten before it is printed. */
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  for (size_t i = 0; i < n; ++i) {
    const dds_entity_t t = dds_create_topic(pp, topics[i].type, topics[i].name, NULL, NULL);
    if (t < 0) return fail(topics[i].name, t);
    topics[i].reader = dds_create_reader(pp, t, qos, NULL);
    if (topics[i].reader < 0) return fail(topics[i].name, topics[i].reader);
    dds_set_status_mask(topics[i].reader, DDS_DATA_AVAILABLE_STATUS);
    dds_waitset_attach(ws, topics[i].reader, (dds_attach_t)i);
  }
  dds_delete_qos(qos);
  const dds_time_t deadline = dds_time() + (dds_duration_t)(timeout_s * 1e9);
  size_t done = 0;
  while (done < n && dds_time() < deadline) {
    dds_waitset_wait_until(ws, NULL, 0, deadline);
    for (size_t i = 0; i < n; ++i) {
      void* samples[64] = {NULL};
      dds_sample_info_t infos[64];
      const dds_return_t got = dds_take(topics[i].reader, samples, infos, 64, 64);
      for (dds_return_t k = 0; k < got; ++k) {
        if (!infos[k].valid_data) continue;
        fprintf(out, "%s", topics[i].name + 4); /* without "pkm/" */
        topics[i].print(out, samples[k]);
        fputc('\n', out);
        if (++topics[i].count == min) ++done;
      }
      if (got > 0) dds_return_loan(topics[i].reader, samples, got);
    }
  }
  fclose(out);
  dds_delete(pp);
  if (done == n) return 0;
  fprintf(stderr, "cyclone_probe: after %.0f s, fewer than %ld samples of:", timeout_s, min);
  for (size_t i = 0; i < n; ++i)
    if (topics[i].count < min) fprintf(stderr, " %s (%ld)", topics[i].name, topics[i].count);
  fputc('\n', stderr);
  return 1;
}

static int publish(dds_domainid_t domain, int action, uint64_t sequence, int readers,
                   double timeout_s) {
  const dds_entity_t pp = dds_create_participant(domain, NULL, NULL);
  if (pp < 0) return fail("create participant", pp);
  const dds_entity_t t =
      dds_create_topic(pp, &pkm_msg_OperatorCommand_desc, "pkm/operator_command", NULL, NULL);
  if (t < 0) return fail("pkm/operator_command", t);
  /* Cyclone's default writer QoS: reliable, volatile, keep last 1 (what pkm's reader asks). */
  const dds_entity_t wr = dds_create_writer(pp, t, NULL, NULL);
  if (wr < 0) return fail("create writer", wr);
  const dds_time_t deadline = dds_time() + (dds_duration_t)(timeout_s * 1e9);
  dds_publication_matched_status_t st = {0};
  const dds_entity_t ws = dds_create_waitset(pp);
  dds_set_status_mask(wr, DDS_PUBLICATION_MATCHED_STATUS);
  dds_waitset_attach(ws, wr, 0);
  while (dds_time() < deadline) {
    dds_get_publication_matched_status(wr, &st);
    if ((int)st.current_count >= readers) break;
    dds_waitset_wait_until(ws, NULL, 0, deadline);
  }
  if ((int)st.current_count < readers) {
    fprintf(stderr, "cyclone_probe: pkm/operator_command: %d of %d readers matched in %.0f s\n",
            (int)st.current_count, readers, timeout_s);
    dds_delete(pp);
    return 1;
  }
  pkm_msg_OperatorCommand c = {sequence, (pkm_msg_OperatorAction)action, -1};
  dds_return_t rc = dds_write(wr, &c);
  if (rc != DDS_RETCODE_OK) return fail("write", rc);
  rc = dds_wait_for_acks(wr, (dds_duration_t)(timeout_s * 1e9));
  dds_delete(pp);
  if (rc != DDS_RETCODE_OK) return fail("wait for acknowledgements", rc);
  return 0;
}

int main(int argc, char** argv) {
  if (argc == 6 && strcmp(argv[1], "sub") == 0) {
    return subscribe((dds_domainid_t)atoi(argv[2]), atol(argv[3]), atof(argv[4]), argv[5]);
  }
  if (argc == 7 && strcmp(argv[1], "pub") == 0) {
    return publish((dds_domainid_t)atoi(argv[2]), atoi(argv[3]), strtoull(argv[4], NULL, 10),
                   atoi(argv[5]), atof(argv[6]));
  }
  fprintf(stderr,
          "usage: cyclone_probe sub DOMAIN MIN TIMEOUT_S OUT_FILE\n"
          "       cyclone_probe pub DOMAIN ACTION SEQUENCE READERS TIMEOUT_S\n");
  return 2;
}
