#pragma once

// Readers and writers of any topic that move serialized payloads (CDR with their encapsulation header)
// without deserializing them: `ralc topic hz|bw|echo` and `ralc record` read 1 MB maps this way, and
// `ralc play` republishes recorded payloads byte for byte. They take the type name the topic's other
// endpoints use, so they match them; their QoS is chosen to be compatible.

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/topic/TopicDataType.hpp>
#include <functional>
#include <string>
#include <vector>

#include "components/common/dds/participant.h"

namespace ralc::monitor {

struct RawSample {
  std::vector<unsigned char> bytes;
};

// Copies payloads in and out unchanged; the type is named as the topic's writers name theirs.
class RawType : public eprosima::fastdds::dds::TopicDataType {
 public:
  explicit RawType(const std::string& type_name);
  bool serialize(void* data, eprosima::fastrtps::rtps::SerializedPayload_t* payload) override;
  bool deserialize(eprosima::fastrtps::rtps::SerializedPayload_t* payload, void* data) override;
  std::function<uint32_t()> getSerializedSizeProvider(void* data) override;
  void* createData() override;
  void deleteData(void* data) override;
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle, bool force_md5) override;
};

struct RawSubscriptionOptions {
  std::string topic;
  std::string type;
  bool reliable = true;  // false: best effort, which matches every writer
  int depth = 20;        // keep last
  // Transient local: also the samples a latched writer kept (matches transient local writers only).
  bool transient_local = false;
};

class RawSubscription : public eprosima::fastdds::dds::DataReaderListener {
 public:
  struct Stamps {
    std::int64_t received_steady_ns = 0;  // this process's steady clock at reception
    std::int64_t received_wall_ns = 0;    // the system clock at reception (MCAP log time)
    std::int64_t source_ns = 0;           // the writer's source timestamp (MCAP publish time)
    bool own_participant = false;         // written by a writer of this reader's own participant
  };
  // `on_sample(bytes, stamps)` runs on a Fast DDS thread.
  using Handler = std::function<void(const std::vector<unsigned char>&, const Stamps&)>;
  RawSubscription(dds::Participant& participant, const RawSubscriptionOptions& options, Handler on_sample);
  ~RawSubscription() override;
  RawSubscription(const RawSubscription&) = delete;
  RawSubscription& operator=(const RawSubscription&) = delete;

  int matched() const;
  // Matched writers of other participants (not counting this participant's own).
  int matched_elsewhere() const;
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override;

 private:
  dds::Participant& participant_;
  eprosima::fastdds::dds::Topic* topic_ = nullptr;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
  Handler on_sample_;
};

struct RawPublicationOptions {
  std::string topic;
  std::string type;
  bool reliable = true;
  bool transient_local = false;
  int depth = 20;  // keep last
};

class RawPublication {
 public:
  RawPublication(dds::Participant& participant, const RawPublicationOptions& options);
  ~RawPublication();
  RawPublication(const RawPublication&) = delete;
  RawPublication& operator=(const RawPublication&) = delete;

  // Publishes `bytes` as they are (they must start with a CDR encapsulation header).
  bool Write(const std::vector<unsigned char>& bytes);
  int matched() const;
  // Matched readers of other participants (not counting this participant's own).
  int matched_elsewhere() const;

 private:
  dds::Participant& participant_;
  eprosima::fastdds::dds::Topic* topic_ = nullptr;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

}  // namespace ralc::monitor
