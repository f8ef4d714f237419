/* The QoS of the four vehicle topics, written out for Cyclone DDS: Cyclone
 * does not read deploy/afeis-profiles.xml (Fast DDS XML), so these functions
 * restate it policy by policy. Change both together. */
#ifndef AFEIS_CYCLONE_QOS_H
#define AFEIS_CYCLONE_QOS_H

#include <dds/dds.h>

/* The topic names, exactly as in the profile file and the topic table. */
#define AFEIS_TOPIC_PROGRAMS "vehicle/programs"
#define AFEIS_TOPIC_ABORT "vehicle/abort"
#define AFEIS_TOPIC_CAPABILITIES "vehicle/capabilities"
#define AFEIS_TOPIC_STATUS "vehicle/status"
#define AFEIS_TOPIC_ACKS "vehicle/acks"

/* A new QoS for a reader or writer of `topic` (one of the four names above):
 * reliability, durability, history, deadline and liveliness as the profile of
 * that name, and the XCDR1 data representation that Fast DDS 2.9 speaks.
 * The profile's reader and writer sides are the same for these policies.
 * Returns NULL for any other topic name. The caller frees it with
 * dds_delete_qos. */
dds_qos_t *afeis_topic_qos(const char *topic);

#endif
