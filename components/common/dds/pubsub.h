#pragma once

// Typed, thin wrappers over a Fast DDS DataWriter / DataReader for one ralc topic. QoS comes from the
// XML profile the topic names (topics.h), never from code. A topic whose declared IDL type differs from
// the C++ type is refused at construction.

#include <fastdds/rtps/common/SerializedPayload.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "components/common/core/topics.h"
#include "components/common/dds/participant.h"
#include "components/common/dds/strand.h"
#include "idl/ralc_type_support.h"

namespace ralc::dds {

namespace detail {

// Counts matched peers and lets a thread wait for a number of them.
class MatchCounter {
 public:
  void Set(int count) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      count_ = count;
    }
    cv_.notify_all();
  }
  int Get() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return count_;
  }
  bool WaitFor(int n, std::chrono::milliseconds timeout) const {
    std::unique_lock<std::mutex> lock(mutex_);
    return cv_.wait_for(lock, timeout, [&] { return count_ >= n; });
  }

 private:
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
  int count_ = 0;
};

template <class T>
eprosima::fastdds::dds::Topic* AcquireTypedTopic(Participant& participant, const common::topics::TopicInfo& info) {
  const std::string type_name = ralc_msgs::TypeSupport<T>::kName;
  if (info.type != type_name) {
    throw std::logic_error("topic '" + std::string(info.name) + "' carries " + std::string(info.type) + ", not " +
                           type_name);
  }
  return participant.AcquireTopic(std::string(info.name), type_name,
                                  [] { return new typename ralc_msgs::TypeSupport<T>::PubSubType(); });
}

// Runs `create()` to make a writer or reader on `topic`; when it throws or returns null the topic reference
// taken for it is released again.
template <class Entity, class Create>
Entity* CreateOnTopic(Participant& participant, eprosima::fastdds::dds::Topic* topic, const std::string& name,
                      const char* what, Create create) {
  Entity* entity = nullptr;
  try {
    entity = create();
  } catch (...) {
    participant.ReleaseTopic(topic);
    throw;
  }
  if (entity == nullptr) {
    participant.ReleaseTopic(topic);
    throw std::runtime_error(std::string("cannot create ") + what + " for topic '" + name + "'");
  }
  return entity;
}

// True for message types with a Header (header().seq()).
template <class T, class = void>
struct HasHeader : std::false_type {};
template <class T>
struct HasHeader<T, std::void_t<decltype(std::declval<const T&>().header().seq())>> : std::true_type {};

}  // namespace detail

namespace detail {
// Fields that measure wall time, which two otherwise identical runs never share: left out of digests.
template <class T>
void ClearWallTimeFields(T&) {}
inline void ClearWallTimeFields(ralc_msgs::PoseGraph& m) {
  m.stats().last_optimization_ms(0);
  m.stats().mean_optimization_ms(0);
}
}  // namespace detail

// FNV-1a digest of `message`'s CDR serialization, wall-time fields left out (for traces that compare
// runs, not for security).
template <class T>
std::uint64_t PayloadDigest(const T& message) {
  typename ralc_msgs::TypeSupport<T>::PubSubType type;
  T m = message;
  detail::ClearWallTimeFields(m);
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&m)());
  if (!type.serialize(&m, &payload)) return 0;
  std::uint64_t h = 1469598103934665603ull;
  for (std::uint32_t i = 0; i < payload.length; ++i) {
    h ^= payload.data[i];
    h *= 1099511628211ull;
  }
  return h;
}

// Called with the Header.seq of each message written or taken (types with a Header only); the lockstep
// client uses it to know what a component has published and received.
using SeqHook = std::function<void(std::uint64_t seq)>;

// Publishes messages of type T on one topic.
template <class T>
class Publisher {
 public:
  Publisher(Participant& participant, const common::topics::TopicInfo& topic)
      : participant_(participant), name_(topic.name) {
    topic_ = detail::AcquireTypedTopic<T>(participant, topic);
    writer_ = detail::CreateOnTopic<eprosima::fastdds::dds::DataWriter>(participant, topic_, name_, "writer", [&] {
      return participant.publisher()->create_datawriter(topic_, participant.WriterQos(std::string(topic.qos_profile)),
                                                        &listener_);
    });
  }

  ~Publisher() {
    participant_.publisher()->delete_datawriter(writer_);
    participant_.ReleaseTopic(topic_);
  }
  Publisher(const Publisher&) = delete;
  Publisher& operator=(const Publisher&) = delete;

  // Sends one message. False when Fast DDS refused it (e.g. history full under KEEP_ALL for too long).
  bool Write(const T& message) {
    if constexpr (detail::HasHeader<T>::value) {
      if (seq_offset_ != 0) {
        T shifted = message;
        shifted.header().seq(message.header().seq() + seq_offset_);
        return WriteAsIs(shifted);
      }
    }
    return WriteAsIs(message);
  }

  void SetWriteHook(SeqHook hook) { write_hook_ = std::move(hook); }
  // Added to every Header.seq written: a restarted component's messages then number after its earlier
  // run's, which receivers under lockstep still hold as the topic's watermark (docs/faults.md).
  void SetSeqOffset(std::uint64_t offset) { seq_offset_ = offset; }

  int MatchedCount() const { return listener_.matched.Get(); }
  // Waits until at least `n` readers matched. False on timeout.
  bool WaitForMatched(int n, std::chrono::milliseconds timeout) const { return listener_.matched.WaitFor(n, timeout); }
  // Waits until every matched reliable reader acknowledged every message written. False on timeout.
  bool WaitForAcknowledgments(std::chrono::milliseconds timeout) {
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(timeout).count();
    eprosima::fastrtps::Duration_t d(static_cast<int32_t>(ns / 1000000000), static_cast<uint32_t>(ns % 1000000000));
    return writer_->wait_for_acknowledgments(d) == ReturnCode_t::RETCODE_OK;
  }

  const std::string& topic_name() const { return name_; }
  eprosima::fastdds::dds::DataWriter* raw() const { return writer_; }

 private:
  bool WriteAsIs(const T& message) {
    const bool ok = writer_->write(const_cast<T*>(&message));
    if constexpr (detail::HasHeader<T>::value) {
      if (ok && write_hook_) write_hook_(message.header().seq());
    }
    return ok;
  }

  struct Listener : eprosima::fastdds::dds::DataWriterListener {
    void on_publication_matched(eprosima::fastdds::dds::DataWriter*,
                                const eprosima::fastdds::dds::PublicationMatchedStatus& status) override {
      matched.Set(status.current_count);
    }
    detail::MatchCounter matched;
  };

  Participant& participant_;
  std::string name_;
  Listener listener_;
  SeqHook write_hook_;
  std::uint64_t seq_offset_ = 0;
  eprosima::fastdds::dds::Topic* topic_ = nullptr;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;
};

// Receives messages of type T on one topic and hands each valid sample to a callback, under a strand
// (see strand.h: on the receiving thread when the strand is free, else on the strand's worker). The sample passed to
// the callback is only valid during the call.
template <class T>
class Subscriber {
 public:
  using Callback = std::function<void(const T&)>;

  // With no strand, the subscriber uses one of its own (its callbacks are still serialized).
  // `receive_hook` runs under the strand after the callback of every message (types with a Header).
  Subscriber(Participant& participant, const common::topics::TopicInfo& topic, Callback callback,
             std::shared_ptr<Strand> strand = nullptr, SeqHook receive_hook = nullptr)
      : participant_(participant),
        name_(topic.name),
        listener_(std::move(callback), std::move(strand), std::move(receive_hook)) {
    topic_ = detail::AcquireTypedTopic<T>(participant, topic);
    reader_ = detail::CreateOnTopic<eprosima::fastdds::dds::DataReader>(participant, topic_, name_, "reader", [&] {
      return participant.subscriber()->create_datareader(topic_, participant.ReaderQos(std::string(topic.qos_profile)),
                                                         &listener_);
    });
  }

  ~Subscriber() {
    listener_.Detach();  // no drain runs after this, so the reader can go
    reader_->set_listener(nullptr);
    participant_.subscriber()->delete_datareader(reader_);
    participant_.ReleaseTopic(topic_);
  }
  Subscriber(const Subscriber&) = delete;
  Subscriber& operator=(const Subscriber&) = delete;

  int MatchedCount() const { return listener_.matched.Get(); }
  // Waits until at least `n` writers matched. False on timeout.
  bool WaitForMatched(int n, std::chrono::milliseconds timeout) const { return listener_.matched.WaitFor(n, timeout); }

  const std::string& topic_name() const { return name_; }
  eprosima::fastdds::dds::DataReader* raw() const { return reader_; }

 private:
  struct Listener : eprosima::fastdds::dds::DataReaderListener {
    Listener(Callback cb, std::shared_ptr<Strand> s, SeqHook hook)
        : callback(std::move(cb)),
          receive_hook(std::move(hook)),
          strand(s ? std::move(s) : std::make_shared<Strand>()),
          source(strand->AddSource([this] { Drain(); })) {}
    ~Listener() override { Detach(); }
    Listener(const Listener&) = delete;
    Listener& operator=(const Listener&) = delete;

    void Detach() { strand->RemoveSource(source); }

    // Fast DDS calls this holding the reader's mutex: it must not wait for the strand (strand.h).
    void on_data_available(eprosima::fastdds::dds::DataReader* r) override {
      reader.store(r);
      strand->Notify(source);
    }

    // Under the strand: takes and handles every sample the reader has.
    void Drain() {
      eprosima::fastdds::dds::DataReader* r = reader.load();
      if (r == nullptr) return;
      eprosima::fastdds::dds::SampleInfo info;
      while (r->take_next_sample(&sample, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        callback(sample);
        if constexpr (detail::HasHeader<T>::value) {
          if (receive_hook) receive_hook(sample.header().seq());
        }
      }
    }
    void on_subscription_matched(eprosima::fastdds::dds::DataReader*,
                                 const eprosima::fastdds::dds::SubscriptionMatchedStatus& status) override {
      matched.Set(status.current_count);
    }

    Callback callback;
    SeqHook receive_hook;
    std::shared_ptr<Strand> strand;
    Strand::SourceId source;
    std::atomic<eprosima::fastdds::dds::DataReader*> reader{nullptr};
    T sample;  // reused between takes (under the strand), so large sequences keep their capacity
    detail::MatchCounter matched;
  };

  Participant& participant_;
  std::string name_;
  Listener listener_;
  eprosima::fastdds::dds::Topic* topic_ = nullptr;
  eprosima::fastdds::dds::DataReader* reader_ = nullptr;
};

}  // namespace ralc::dds
