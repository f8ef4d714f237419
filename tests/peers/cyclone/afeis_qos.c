/* deploy/afeis-profiles.xml, the vehicle topics, in Cyclone DDS calls. */
#include "afeis_qos.h"

#include <string.h>

/* Policies common to every AFEIS reliable topic. */
static dds_qos_t *reliable_qos(dds_durability_kind_t durability, dds_history_kind_t history, int32_t depth) {
  dds_qos_t *qos = dds_create_qos();
  /* Fast DDS's default max_blocking_time is 100 ms; Cyclone's too. */
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_MSECS(100));
  dds_qset_durability(qos, durability);
  dds_qset_history(qos, history, depth);
  /* Fast DDS 2.9 neither writes nor reads XCDR2: a Cyclone writer announcing
   * XCDR2 does not match a Fast DDS reader, and an XCDR2 payload (encapsulation
   * 0x0006/0x0007) would not deserialize. Say XCDR1 explicitly rather than rely
   * on Cyclone's default for final types. */
  const dds_data_representation_id_t xcdr1[] = {DDS_DATA_REPRESENTATION_XCDR1};
  dds_qset_data_representation(qos, 1, xcdr1);
  return qos;
}

dds_qos_t *afeis_topic_qos(const char *topic) {
  if (strcmp(topic, AFEIS_TOPIC_PROGRAMS) == 0 || strcmp(topic, AFEIS_TOPIC_CAPABILITIES) == 0) {
    /* reliable, transient local, keep last 1 */
    return reliable_qos(DDS_DURABILITY_TRANSIENT_LOCAL, DDS_HISTORY_KEEP_LAST, 1);
  }
  if (strcmp(topic, AFEIS_TOPIC_STATUS) == 0) {
    /* reliable, volatile, keep last 1, deadline 1 s, liveliness AUTOMATIC 1.5 s.
     * (The profile's announcement_period 0.5 s is a Fast DDS writer setting;
     * Cyclone schedules its own liveliness messages from the lease.) */
    dds_qos_t *qos = reliable_qos(DDS_DURABILITY_VOLATILE, DDS_HISTORY_KEEP_LAST, 1);
    dds_qset_deadline(qos, DDS_SECS(1));
    dds_qset_liveliness(qos, DDS_LIVELINESS_AUTOMATIC, DDS_MSECS(1500));
    return qos;
  }
  if (strcmp(topic, AFEIS_TOPIC_ABORT) == 0) {
    /* reliable, volatile, keep last 8 */
    return reliable_qos(DDS_DURABILITY_VOLATILE, DDS_HISTORY_KEEP_LAST, 8);
  }
  if (strcmp(topic, AFEIS_TOPIC_ACKS) == 0) {
    /* reliable, volatile, keep all */
    return reliable_qos(DDS_DURABILITY_VOLATILE, DDS_HISTORY_KEEP_ALL, DDS_LENGTH_UNLIMITED);
  }
  return NULL;
}
