#include "components/monitor/node/graph_watcher.h"

#include <fastdds/rtps/participant/ParticipantDiscoveryInfo.h>
#include <fastdds/rtps/reader/ReaderDiscoveryInfo.h>
#include <fastdds/rtps/writer/WriterDiscoveryInfo.h>

#include <algorithm>
#include <set>
#include <sstream>

namespace ralc::monitor {
namespace rtps = eprosima::fastrtps::rtps;

namespace {

template <class T>
std::string Str(const T& v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

std::string Durability(eprosima::fastdds::dds::DurabilityQosPolicyKind_t kind) {
  switch (kind) {
    case eprosima::fastdds::dds::VOLATILE_DURABILITY_QOS: return "volatile";
    case eprosima::fastdds::dds::TRANSIENT_LOCAL_DURABILITY_QOS: return "transient_local";
    case eprosima::fastdds::dds::TRANSIENT_DURABILITY_QOS: return "transient";
    case eprosima::fastdds::dds::PERSISTENT_DURABILITY_QOS: return "persistent";
  }
  return "?";
}

// A writer's or reader's announcement (WriterProxyData / ReaderProxyData share these accessors).
template <class ProxyData>
GraphWatcher::Endpoint Describe(const ProxyData& d, const std::string& guid, bool writer) {
  GraphWatcher::Endpoint e;
  e.writer = writer;
  e.prefix = Str(d.guid().guidPrefix);
  e.info.guid = guid;
  e.info.topic = d.topicName().to_string();
  e.info.type = d.typeName().to_string();
  e.info.reliable = d.m_qos.m_reliability.kind == eprosima::fastdds::dds::RELIABLE_RELIABILITY_QOS;
  e.info.durability = Durability(d.m_qos.m_durability.kind);
  return e;
}

}  // namespace

GraphWatcher::GraphWatcher(const std::string& tool_name, int domain, const std::string& profile_file) {
  dds::ParticipantOptions options{tool_name, domain, profile_file};
  options.identity = "monitor";  // with DDS Security ($RALC_SECURITY_DIR): the read-only tools' role
  options.listener = this;
  participant_ = std::make_unique<dds::Participant>(options);
  std::lock_guard<std::mutex> lock(mutex_);
  own_prefix_ = Str(participant_->raw()->guid().guidPrefix);
}

GraphWatcher::~GraphWatcher() {
  participant_.reset();  // no callback after this
}

void GraphWatcher::on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                            rtps::ParticipantDiscoveryInfo&& info) {
  const std::string prefix = Str(info.info.m_guid.guidPrefix);
  std::lock_guard<std::mutex> lock(mutex_);
  switch (info.status) {
    case rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT:
    case rtps::ParticipantDiscoveryInfo::CHANGED_QOS_PARTICIPANT:
      participants_[prefix] = info.info.m_participantName.to_string();
      break;
    default:  // removed, dropped, ignored: its endpoints go too
      participants_.erase(prefix);
      for (auto it = endpoints_.begin(); it != endpoints_.end();) {
        it = it->second.prefix == prefix ? endpoints_.erase(it) : std::next(it);
      }
  }
}

void GraphWatcher::on_publisher_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                          rtps::WriterDiscoveryInfo&& info) {
  const std::string guid = Str(info.info.guid());
  std::lock_guard<std::mutex> lock(mutex_);
  if (info.status == rtps::WriterDiscoveryInfo::REMOVED_WRITER) {
    endpoints_.erase(guid);
    return;
  }
  endpoints_[guid] = Describe(info.info, guid, true);
}

void GraphWatcher::on_subscriber_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                           rtps::ReaderDiscoveryInfo&& info) {
  const std::string guid = Str(info.info.guid());
  std::lock_guard<std::mutex> lock(mutex_);
  if (info.status == rtps::ReaderDiscoveryInfo::REMOVED_READER) {
    endpoints_.erase(guid);
    return;
  }
  endpoints_[guid] = Describe(info.info, guid, false);
}

bool TopicSummary::WritersReliable() const {
  return std::all_of(writers.begin(), writers.end(), [](const EndpointInfo& e) { return e.reliable; });
}

bool TopicSummary::WritersLatched() const {
  return std::all_of(writers.begin(), writers.end(), [](const EndpointInfo& e) { return e.durability != "volatile"; });
}

std::vector<TopicSummary> GraphWatcher::Topics() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::map<std::string, TopicSummary> topics;
  std::map<std::string, std::set<std::string>> types;
  for (const auto& [guid, e] : endpoints_) {
    if (e.prefix == own_prefix_) continue;
    TopicSummary& t = topics[e.info.topic];
    t.name = e.info.topic;
    EndpointInfo info = e.info;
    const auto p = participants_.find(e.prefix);
    info.participant = p == participants_.end() ? "?" : p->second;
    if (e.writer) {
      types[t.name].insert(info.type);
      t.writers.push_back(info);
    } else {
      t.readers.push_back(info);
      if (t.writers.empty() && types[t.name].empty()) t.type = info.type;
    }
  }
  std::vector<TopicSummary> out;
  for (auto& [name, t] : topics) {
    std::string joined;
    for (const auto& type : types[name]) joined += (joined.empty() ? "" : " | ") + type;
    if (!joined.empty()) t.type = joined;
    out.push_back(std::move(t));
  }
  return out;
}

std::vector<std::string> GraphWatcher::Participants() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<std::string> names;
  for (const auto& [prefix, name] : participants_) {
    if (prefix != own_prefix_) names.push_back(name);
  }
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace ralc::monitor
