#include "components/monitor/node/raw_endpoints.h"

#include <chrono>
#include <cstring>
#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <stdexcept>

namespace ralc::monitor {
namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::rtps::SerializedPayload_t;

// Payloads grow as needed (DYNAMIC_RESERVE below); this is only the first guess Fast DDS sizes pools by.
constexpr std::uint32_t kInitialTypeSize = 64 * 1024;

RawType::RawType(const std::string& type_name) {
  setName(type_name.c_str());
  m_typeSize = kInitialTypeSize;
  m_isGetKeyDefined = false;
}

bool RawType::serialize(void* data, SerializedPayload_t* payload) {
  const auto* s = static_cast<RawSample*>(data);
  // The writer's payload pool sized the payload from getSerializedSizeProvider; at least the header.
  if (payload->max_size < s->bytes.size() || s->bytes.size() < 4) return false;
  std::memcpy(payload->data, s->bytes.data(), s->bytes.size());
  payload->length = static_cast<std::uint32_t>(s->bytes.size());
  payload->encapsulation = s->bytes[1] == 1 ? CDR_LE : CDR_BE;
  return true;
}

bool RawType::deserialize(SerializedPayload_t* payload, void* data) {
  auto* s = static_cast<RawSample*>(data);
  s->bytes.assign(payload->data, payload->data + payload->length);
  return true;
}

std::function<uint32_t()> RawType::getSerializedSizeProvider(void* data) {
  return [data] { return static_cast<uint32_t>(static_cast<RawSample*>(data)->bytes.size()); };
}

void* RawType::createData() { return new RawSample(); }
void RawType::deleteData(void* data) { delete static_cast<RawSample*>(data); }
bool RawType::getKey(void*, eprosima::fastrtps::rtps::InstanceHandle_t*, bool) { return false; }

namespace {

// The topic for a raw endpoint. A participant holds one type support per type name: when a typed
// endpoint registered the generated one first, raw bytes would be handed to the generated serializer
// (memory corruption), so that is refused.
fdds::Topic* AcquireRawTopic(dds::Participant& participant, const std::string& topic, const std::string& type) {
  fdds::Topic* t = participant.AcquireTopic(topic, type, [type] { return new RawType(type); });
  const fdds::TypeSupport support = participant.raw()->find_type(type);
  if (dynamic_cast<RawType*>(support.get()) == nullptr) {
    participant.ReleaseTopic(t);
    throw std::logic_error("type " + type + " of '" + topic +
                           "' is registered with its generated support in this participant: a raw endpoint needs "
                           "a participant without typed endpoints of that type");
  }
  return t;
}

}  // namespace

RawSubscription::RawSubscription(dds::Participant& participant, const RawSubscriptionOptions& options,
                                 Handler on_sample)
    : participant_(participant), on_sample_(std::move(on_sample)) {
  const std::string type = options.type;
  topic_ = AcquireRawTopic(participant_, options.topic, type);
  fdds::DataReaderQos qos = participant_.subscriber()->get_default_datareader_qos();
  qos.reliability().kind = options.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  // Volatile matches writers of every durability; transient local gets a latched writer's samples.
  qos.durability().kind =
      options.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = options.depth;
  qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_RESERVE_MEMORY_MODE;
  qos.data_sharing().off();  // the raw type is not plain: no data sharing with any writer anyway
  reader_ = participant_.subscriber()->create_datareader(topic_, qos, this);
  if (reader_ == nullptr) {
    participant_.ReleaseTopic(topic_);
    throw std::runtime_error("cannot create a reader of '" + options.topic + "' (" + type + ")");
  }
}

RawSubscription::~RawSubscription() {
  if (reader_ != nullptr) {
    reader_->set_listener(nullptr);
    participant_.subscriber()->delete_datareader(reader_);
  }
  if (topic_ != nullptr) participant_.ReleaseTopic(topic_);
}

int RawSubscription::matched() const {
  fdds::SubscriptionMatchedStatus status;
  reader_->get_subscription_matched_status(status);
  return status.current_count;
}

namespace {

// Handles (GUIDs) whose participant is not `own`.
int Elsewhere(const std::vector<fdds::InstanceHandle_t>& handles, const eprosima::fastrtps::rtps::GuidPrefix_t& own) {
  int n = 0;
  for (const auto& h : handles) n += eprosima::fastrtps::rtps::iHandle2GUID(h).guidPrefix == own ? 0 : 1;
  return n;
}

}  // namespace

int RawSubscription::matched_elsewhere() const {
  std::vector<fdds::InstanceHandle_t> handles;
  reader_->get_matched_publications(handles);
  return Elsewhere(handles, participant_.raw()->guid().guidPrefix);
}

void RawSubscription::on_data_available(fdds::DataReader* reader) {
  RawSample sample;
  fdds::SampleInfo info;
  while (reader->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
    if (!info.valid_data) continue;
    Stamps t;
    t.received_steady_ns =
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
            .count();
    t.received_wall_ns =
        std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
            .count();
    t.source_ns = info.source_timestamp.to_ns();
    t.own_participant = info.sample_identity.writer_guid().guidPrefix == participant_.raw()->guid().guidPrefix;
    on_sample_(sample.bytes, t);
  }
}

RawPublication::RawPublication(dds::Participant& participant, const RawPublicationOptions& options)
    : participant_(participant) {
  const std::string type = options.type;
  topic_ = AcquireRawTopic(participant_, options.topic, type);
  fdds::DataWriterQos qos = participant_.publisher()->get_default_datawriter_qos();
  qos.reliability().kind = options.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
  qos.durability().kind =
      options.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = options.depth;
  qos.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_RESERVE_MEMORY_MODE;
  qos.data_sharing().off();
  writer_ = participant_.publisher()->create_datawriter(topic_, qos);
  if (writer_ == nullptr) {
    participant_.ReleaseTopic(topic_);
    throw std::runtime_error("cannot create a writer of '" + options.topic + "' (" + type + ")");
  }
}

RawPublication::~RawPublication() {
  if (writer_ != nullptr) participant_.publisher()->delete_datawriter(writer_);
  if (topic_ != nullptr) participant_.ReleaseTopic(topic_);
}

bool RawPublication::Write(const std::vector<unsigned char>& bytes) {
  RawSample s{bytes};
  return writer_->write(&s);
}

int RawPublication::matched() const {
  fdds::PublicationMatchedStatus status;
  writer_->get_publication_matched_status(status);
  return status.current_count;
}

int RawPublication::matched_elsewhere() const {
  std::vector<fdds::InstanceHandle_t> handles;
  writer_->get_matched_subscriptions(handles);
  return Elsewhere(handles, participant_.raw()->guid().guidPrefix);
}

}  // namespace ralc::monitor
