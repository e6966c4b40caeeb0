#include "components/common/dds/participant.h"

#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/xmlparser/XMLProfileManager.h>
#include <spdlog/spdlog.h>

#include <cstdlib>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <filesystem>
#include <set>
#include <stdexcept>

#include "components/common/core/errors.h"
#include "components/common/core/process_info.h"
#include "components/common/core/topics.h"
#include "components/common/dds/log_bridge.h"
#include "components/security/core/security.h"
#include "idl/ralc_msgs.h"

namespace fdds = eprosima::fastdds::dds;

namespace ralc::dds {
namespace {

using common::InputError;

std::mutex& ProfilesMutex() {
  static std::mutex m;
  return m;
}

// Participant ids to try, lowest first, skipping those whose shared-memory ports exist in /dev/shm: a live
// participant's, or the zombie of a killed one. Fast DDS would otherwise give a restarted process the
// killed one's id, and with it the killed one's ports, which live peers still have mapped: they keep
// pushing into the dead ring buffer, and the restarted process stays deaf to them until that fills up.
std::vector<int> CandidateParticipantIds(int domain, const eprosima::fastrtps::rtps::PortParameters& port) {
  constexpr int kMaxIds = 120;  // 10 + 2 * 120 stays inside one domain's 250 ports
  std::vector<int> ids;
  for (int id = 0; id < kMaxIds && ids.size() < 8; ++id) {
    const int meta = port.portBase + port.domainIDGain * domain + port.offsetd1 + port.participantIDGain * id;
    const int user = port.portBase + port.domainIDGain * domain + port.offsetd3 + port.participantIDGain * id;
    const bool taken = std::filesystem::exists("/dev/shm/fastrtps_port" + std::to_string(meta)) ||
                       std::filesystem::exists("/dev/shm/fastrtps_port" + std::to_string(user));
    if (!taken) ids.push_back(id);
  }
  return ids;
}

}  // namespace

std::string ResolveProfileFile(const std::string& explicit_path) {
  std::string path = explicit_path;
  std::string origin = "--profile";
  if (path.empty()) {
    if (const char* env = std::getenv("RALC_DDS_PROFILE"); env != nullptr && *env != '\0') {
      path = env;
      origin = "RALC_DDS_PROFILE";
    }
  }
  if (!path.empty()) {
    if (!std::filesystem::is_regular_file(path))
      throw InputError(path, "", "DDS profile file not found (from " + origin + ")");
    return path;
  }
  return DefaultProfileFile();
}

std::string DefaultProfileFile() {
  std::vector<std::string> candidates;
  const std::string exe_dir = common::ExecutableDir();
  if (!exe_dir.empty()) {
    candidates.push_back(exe_dir + "/../share/ralc/profiles/" + kDefaultProfileName);
    candidates.push_back(exe_dir + "/../../deploy/profiles/" + kDefaultProfileName);
  }
#ifdef RALC_SOURCE_PROFILE_DIR
  candidates.push_back(std::string(RALC_SOURCE_PROFILE_DIR) + "/" + kDefaultProfileName);
#endif
  for (const auto& c : candidates) {
    if (std::filesystem::is_regular_file(c)) return std::filesystem::weakly_canonical(c).string();
  }
  throw InputError(kDefaultProfileName, "",
                   "default DDS profile not found beside the executable or in the source tree; pass --profile");
}

void LoadProfiles(const std::string& path) {
  std::lock_guard<std::mutex> lock(ProfilesMutex());
  static std::set<std::string> loaded;
  const std::string canonical = std::filesystem::weakly_canonical(path).string();
  if (loaded.count(canonical) != 0) return;
  if (!std::filesystem::is_regular_file(canonical)) throw InputError(path, "", "DDS profile file not found");
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  LogCapture capture;
  if (factory->load_XML_profiles_file(canonical) != ReturnCode_t::RETCODE_OK) {
    const auto entries = capture.Entries();
    throw InputError(
        path, "", "not a valid Fast DDS XML profile file" + (entries.empty() ? std::string() : ": " + entries.front()));
  }
  fdds::DomainParticipantQos qos;
  if (factory->get_participant_qos_from_profile(kParticipantProfile, qos) != ReturnCode_t::RETCODE_OK) {
    throw InputError(path, kParticipantProfile, "participant profile missing");
  }
  loaded.insert(canonical);
}

std::vector<std::string> MissingQosProfiles() {
  namespace xml = eprosima::fastrtps::xmlparser;
  std::vector<std::string> missing;
  for (const auto& name : common::topics::kQosProfiles) {
    eprosima::fastrtps::PublisherAttributes pub;
    eprosima::fastrtps::SubscriberAttributes sub;
    if (xml::XMLProfileManager::fillPublisherAttributes(std::string(name), pub, false) != xml::XMLP_ret::XML_OK) {
      missing.push_back("data_writer " + std::string(name));
    }
    if (xml::XMLProfileManager::fillSubscriberAttributes(std::string(name), sub, false) != xml::XMLP_ret::XML_OK) {
      missing.push_back("data_reader " + std::string(name));
    }
  }
  return missing;
}

std::string ResolveSecurityDir(const std::string& explicit_dir) {
  const char* env = std::getenv("RALC_SECURITY_DIR");
  const std::string dir = !explicit_dir.empty() ? explicit_dir : env != nullptr ? env : "";
  // Absolute, so that it means the same in the processes a launcher starts elsewhere.
  return dir.empty() ? dir : std::filesystem::absolute(dir).lexically_normal().string();
}

int DefaultDomainId() {
  if (const char* env = std::getenv("RALC_DOMAIN_ID"); env != nullptr && *env != '\0') {
    char* end = nullptr;
    const long v = std::strtol(env, &end, 10);
    if (end == env || *end != '\0')
      throw InputError("", "RALC_DOMAIN_ID", std::string("not an integer: '") + env + "'");
    ValidateDomainId(static_cast<int>(v), "RALC_DOMAIN_ID");
    return static_cast<int>(v);
  }
  return 0;
}

void ValidateDomainId(int domain, const std::string& flag) {
  if (domain < 0 || domain > kMaxDomainId) {
    throw InputError("", flag,
                     "domain id out of range [0, " + std::to_string(kMaxDomainId) + "], got " + std::to_string(domain));
  }
}

std::string DomainIdWarning(int domain) {
  // RTPS well-known ports: 7400 + 250 * domain + {0, 1} (multicast) and + {10, 11} + 2 * participant id
  // (unicast), for the first 50 participants (a stack has a dozen).
  constexpr int kPortBase = 7400, kDomainGain = 250, kParticipants = 50;
  constexpr int kEphemeralFirst = 32768, kEphemeralLast = 60999;
  const int first = kPortBase + kDomainGain * domain, last = first + 11 + 2 * (kParticipants - 1);
  if (last < kEphemeralFirst || first > kEphemeralLast) return "";
  return "DDS domain " + std::to_string(domain) + " uses UDP ports " + std::to_string(first) + "-" +
         std::to_string(last) +
         ", inside Linux's ephemeral range (32768-60999): other sockets may take them and "
         "discovery fail now and then; domains 0-101 are safe";
}

Participant::Participant(const ParticipantOptions& options)
    : name_(options.name), domain_(options.domain), profile_file_(options.profile_file) {
  ValidateDomainId(domain_);
  InstallLogBridge();
  if (const std::string w = DomainIdWarning(domain_); !w.empty()) spdlog::warn("{}", w);
  LoadProfiles(profile_file_);
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  fdds::DomainParticipantQos qos;
  factory->get_participant_qos_from_profile(kParticipantProfile, qos);
  qos.name(name_);
  security_dir_ = ResolveSecurityDir(options.security_dir);
  if (!security_dir_.empty()) {
    identity_ = options.identity.empty() ? name_ : options.identity;
    // InputError naming what is missing.
    for (const auto& [key, value] : security::ParticipantProperties(security_dir_, identity_)) {
      qos.properties().properties().emplace_back(key, value);
    }
  }
  // With DDS Security the shared-memory transport is left out too: with it, Fast DDS 2.9 secured stacks
  // stalled for good at their start (a pair of participants never matched: 4 of 6 two_rooms runs here),
  // over UDP on loopback none did (0 of 16).
  if (!options.shared_memory || !security_dir_.empty()) {
    auto& transports = qos.transport().user_transports;
    std::vector<std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface>> kept;
    for (const auto& t : transports) {
      if (!std::dynamic_pointer_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor>(t)) kept.push_back(t);
    }
    if (!kept.empty() && !qos.transport().use_builtin_transports) transports = kept;
  }
  // Discovery callbacks only: with data_available in the mask, a participant listener would take every
  // reader's samples away from the reader's own listener.
  const fdds::StatusMask mask = fdds::StatusMask::none();
  if (qos.wire_protocol().participant_id < 0) {
    // Two processes starting at once may pick the same id: the second fails to bind and tries the next.
    LogCapture quiet;
    for (const int id : CandidateParticipantIds(domain_, qos.wire_protocol().port)) {
      qos.wire_protocol().participant_id = id;
      participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(domain_), qos, options.listener, mask);
      if (participant_ != nullptr) break;
    }
    qos.wire_protocol().participant_id = -1;
  }
  if (participant_ == nullptr) {
    participant_ = factory->create_participant(static_cast<fdds::DomainId_t>(domain_), qos, options.listener, mask);
  }
  if (participant_ == nullptr) {
    throw std::runtime_error("cannot create DDS participant '" + name_ + "' on domain " + std::to_string(domain_) +
                             (identity_.empty() ? std::string()
                                                : " with identity '" + identity_ + "' of " + security_dir_ +
                                                      " (Fast DDS's security log above says why)"));
  }
  publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw std::runtime_error("cannot create DDS publisher/subscriber for '" + name_ + "'");
  }
}

Participant::~Participant() {
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

fdds::Topic* Participant::AcquireTopic(const std::string& name, const std::string& type_name,
                                       const std::function<fdds::TopicDataType*()>& make_type) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = topics_.find(name);
  if (it != topics_.end()) {
    if (it->second.type_name != type_name) {
      throw std::logic_error("topic '" + name + "' already exists with type " + it->second.type_name + ", not " +
                             type_name);
    }
    ++it->second.refs;
    return it->second.topic;
  }
  if (participant_->find_type(type_name).empty()) {
    fdds::TypeSupport type(make_type());
    if (type.register_type(participant_) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("cannot register type " + type_name);
    }
  }
  fdds::Topic* topic = participant_->create_topic(name, type_name, fdds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw std::runtime_error("cannot create topic '" + name + "'");
  topics_[name] = TopicEntry{topic, type_name, 1};
  return topic;
}

void Participant::ReleaseTopic(fdds::Topic* topic) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (auto it = topics_.begin(); it != topics_.end(); ++it) {
    if (it->second.topic != topic) continue;
    if (--it->second.refs == 0) {
      participant_->delete_topic(topic);
      topics_.erase(it);
    }
    return;
  }
}

fdds::DataWriterQos Participant::WriterQos(const std::string& profile) const {
  fdds::DataWriterQos qos;
  if (publisher_->get_datawriter_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw InputError(profile_file_, profile, "data_writer profile missing");
  }
  return qos;
}

fdds::DataReaderQos Participant::ReaderQos(const std::string& profile) const {
  fdds::DataReaderQos qos;
  if (subscriber_->get_datareader_qos_from_profile(profile, qos) != ReturnCode_t::RETCODE_OK) {
    throw InputError(profile_file_, profile, "data_reader profile missing");
  }
  return qos;
}

}  // namespace ralc::dds
