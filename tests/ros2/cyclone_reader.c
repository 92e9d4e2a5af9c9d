// A subscriber of another DDS vendor (Eclipse Cyclone DDS) typed by the ROS 2 message, as a
// ROS 2 node on rmw_cyclonedds would be: type edgestamp_msgs::msg::dds_::Estimate_ (idlc's C
// of ros2/edgestamp_msgs/msg/Estimate.idl, converted by tests/ros2/dds_idl.py), keyless, on
// the DDS topic rt/<prefix>estimates, over UDP on loopback with unicast discovery only. It
// prints every sample's values to the last bit, for tests/ros2/test_ros2_wire.cpp.
//
//   cyclone_reader DOMAIN TOPIC COUNT SECONDS
//
// stdout: one line per sample: axis estimator source_sequence_number status position
//         velocity acceleration sample_time_s, the doubles as C99 hex floats (%a): exact.
// stderr: "cyclone_reader: matched N writers" whenever the match count changes, a summary.
// COUNT counts fresh estimates: STALE republications (the host's bit 1 << 19, when a card
// falls silent or a loaded machine delays a batch) are printed but not counted.
// Exit 0 after COUNT fresh samples, 1 when SECONDS pass first, 2 for bad arguments, 3 when Cyclone
// DDS refuses an entity.
#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds/dds.h"
#include "edgestamp_msgs_dds.h"

enum { kBatch = 64 };
static const uint32_t kStale = 1u << 19;  // runtime/core/include/edgestamp/core/host_status.hpp

// Loopback only, no multicast, unicast discovery as edgestamp's udp transport does it: Fast
// DDS's participants send to 127.0.0.1 at the discovery ports of participant ids 0..31, and
// Cyclone takes the first free index ("auto") so that it listens on one of them; the Peer
// without a port makes Cyclone send to those of indices 0..MaxAutoParticipantIndex.
static const char kConfig[] =
    "<CycloneDDS><Domain id=\"any\">"
    "<General><Interfaces><NetworkInterface address=\"127.0.0.1\"/></Interfaces>"
    "<AllowMulticast>false</AllowMulticast></General>"
    "<Discovery><ParticipantIndex>auto</ParticipantIndex>"
    "<MaxAutoParticipantIndex>31</MaxAutoParticipantIndex>"
    "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery>"
    "</Domain></CycloneDDS>";

static int parse_long(const char* text, long min, long max, long* out) {
  char* end = NULL;
  const long value = strtol(text, &end, 10);
  if (end == text || *end != '\0' || value < min || value > max) return 0;
  *out = value;
  return 1;
}

static int refused(const char* what, dds_return_t rc) {
  fprintf(stderr, "cyclone_reader: Cyclone DDS refused %s: %s\n", what, dds_strretcode(rc));
  return 3;
}

int main(int argc, char** argv) {
  long domain = 0, count = 0, seconds = 0;
  if (argc != 5 || !parse_long(argv[1], 0, 232, &domain) ||
      !parse_long(argv[3], 1, 100000000, &count) || !parse_long(argv[4], 1, 3600, &seconds)) {
    fprintf(stderr, "usage: cyclone_reader DOMAIN(0..232) TOPIC COUNT SECONDS\n");
    return 2;
  }
  const dds_domainid_t id = (dds_domainid_t)domain;
  const dds_entity_t dom = dds_create_domain(id, kConfig);
  if (dom < 0) return refused("the domain configuration", dom);
  const dds_entity_t participant = dds_create_participant(id, NULL, NULL);
  if (participant < 0) return refused("a participant", participant);
  const dds_entity_t topic =
      dds_create_topic(participant, &edgestamp_msgs_msg_dds__Estimate__desc, argv[2], NULL, NULL);
  if (topic < 0) return refused("the topic", topic);

  // What a ROS 2 subscriber with reliable QoS asks for, and enough history that nothing is
  // dropped here: a loss must be the wire's, so that the test sees it.
  dds_qos_t* qos = dds_create_qos();
  dds_qset_reliability(qos, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(qos, DDS_HISTORY_KEEP_ALL, 0);
  dds_qset_durability(qos, DDS_DURABILITY_VOLATILE);
  // Fast DDS 2.9 writes XCDR1 (plain CDR), as rmw_fastrtps does.
  const dds_data_representation_id_t representations[] = {DDS_DATA_REPRESENTATION_XCDR1,
                                                          DDS_DATA_REPRESENTATION_XCDR2};
  dds_qset_data_representation(qos, 2, representations);
  const dds_entity_t reader = dds_create_reader(participant, topic, qos, NULL);
  dds_delete_qos(qos);
  if (reader < 0) return refused("the reader", reader);

  const dds_entity_t waitset = dds_create_waitset(participant);
  const dds_entity_t readable = dds_create_readcondition(reader, DDS_ANY_STATE);
  if (waitset < 0 || readable < 0 || dds_waitset_attach(waitset, readable, 0) < 0) {
    return refused("a wait set", waitset < 0 ? waitset : readable);
  }

  edgestamp_msgs_msg_dds__Estimate_ data[kBatch];
  void* samples[kBatch];
  dds_sample_info_t infos[kBatch];
  for (int i = 0; i < kBatch; ++i) samples[i] = &data[i];
  long received = 0, fresh = 0, invalid = 0;
  uint32_t matched = 0;
  const dds_time_t until = dds_time() + DDS_SECS(seconds);
  while (fresh < count && dds_time() < until) {
    (void)dds_waitset_wait(waitset, NULL, 0, DDS_MSECS(50));
    dds_subscription_matched_status_t status;
    if (dds_get_subscription_matched_status(reader, &status) == DDS_RETCODE_OK &&
        status.current_count != matched) {
      matched = status.current_count;
      fprintf(stderr, "cyclone_reader: matched %" PRIu32 " writers\n", matched);
    }
    for (;;) {
      const int n = dds_take(reader, samples, infos, kBatch, kBatch);
      if (n <= 0) break;
      for (int i = 0; i < n; ++i) {
        if (!infos[i].valid_data) {
          ++invalid;
          continue;
        }
        const edgestamp_msgs_msg_dds__Estimate_* e = &data[i];
        char name[sizeof e->estimator_ + 1];
        memcpy(name, e->estimator_, sizeof e->estimator_);
        name[sizeof e->estimator_] = '\0';  // a name of 32 characters has no terminator
        printf("%" PRIu32 " %s %" PRIu64 " %" PRIu32 " %a %a %a %a\n", e->axis_, name,
               e->source_sequence_number_, e->status_, e->position_, e->velocity_, e->acceleration_,
               e->sample_time_s_);
        ++received;
        if ((e->status_ & kStale) == 0) ++fresh;
      }
    }
  }
  fprintf(stderr, "cyclone_reader: %ld samples (%ld fresh), %ld without data, from %s\n", received,
          fresh, invalid, argv[2]);
  (void)fflush(stdout);
  dds_delete(participant);
  dds_delete(dom);
  return fresh >= count ? 0 : 1;
}
