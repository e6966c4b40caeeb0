#pragma once

// The DDS side of the ralc runtime: one DomainParticipant per process (or per composed container),
// created from the XML profiles in deploy/profiles/. Nodes use Publisher<T> / Subscriber<T> on top.

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace ralc::dds {

// Name of the participant profile every shipped XML file defines.
inline constexpr const char* kParticipantProfile = "ralc_participant";
// File name of the default, localhost-only profile.
inline constexpr const char* kDefaultProfileName = "localhost.xml";
// Highest DDS domain id that Fast DDS's default port mapping allows.
inline constexpr int kMaxDomainId = 232;

// The XML profile file to use: `explicit_path` if not empty, else $RALC_DDS_PROFILE, else the shipped
// localhost-only profile (looked up beside the executable, then in the source tree). InputError when the
// chosen file does not exist. There is no fallback to Fast DDS's built-in defaults, which would send
// discovery multicast on every interface.
std::string ResolveProfileFile(const std::string& explicit_path);
// The localhost profile shipped with this build (installed share/ralc/profiles, else the source tree),
// whatever $RALC_DDS_PROFILE says.
std::string DefaultProfileFile();

// Loads an XML profile file into Fast DDS (once per process and path). InputError when it does not
// parse or lacks the ralc participant profile.
void LoadProfiles(const std::string& path);

// The data_writer / data_reader QoS profiles named in topics.h that the loaded XML files lack, as
// "data_writer ralc.sensor"-style entries (empty when complete).
std::vector<std::string> MissingQosProfiles();

// The domain id to use when no --domain is given: $RALC_DOMAIN_ID, else 0.
int DefaultDomainId();

// Checks 0 <= domain <= kMaxDomainId; InputError naming `flag` otherwise.
void ValidateDomainId(int domain, const std::string& flag = "--domain");
// Domains 102-214 put their UDP ports (7400 + 250 * domain + ...) inside Linux's ephemeral range
// (32768-60999), where any program's outgoing sockets may hold them first: discovery then fails now and
// then (seen here: a participant on domain 103 found nobody while two explorations ran). Returns the
// warning for such a domain (a Participant logs it), empty for a safe one.
std::string DomainIdWarning(int domain);

struct ParticipantOptions {
  std::string name;  // participant name, as discovery tools show it
  int domain = 0;
  std::string profile_file;  // resolved path (see ResolveProfileFile)
  // Discovery callbacks from the participant's creation on (monitoring tools); must outlive it.
  eprosima::fastdds::dds::DomainParticipantListener* listener = nullptr;
  // False: leave the profile's shared-memory transport out (when it has another one), for short-lived
  // tools that talk with a running stack (`ralc ctl`, `ralc teleop`). A tool started after another one
  // ended takes its participant id and so its shared-memory ports, which the stack's participants still
  // have mapped from talking to the first: they keep writing into the ended one's ring buffer and the new
  // tool hears nothing from them (seen: `ralc teleop` never got exploration/state). UDP on loopback has
  // no such state.
  bool shared_memory = true;
  // DDS Security (docs/security.md): a directory made by `ralc security init` ($RALC_SECURITY_DIR when
  // empty; no security when both are) and the identity in it to take (`name` when empty: a component's
  // type; tools name their role, e.g. "monitor"). The builtin PKI-DH, Access-Permissions and AES-GCM-GMAC
  // plugins then guard everything this participant does, over the profile's UDP transport only (see
  // participant.cc: shared memory and security stalled).
  std::string security_dir{};
  std::string identity{};
};

// The security directory a participant with `explicit_dir` uses: it, else $RALC_SECURITY_DIR (made
// absolute), else "".
std::string ResolveSecurityDir(const std::string& explicit_dir);

// Owns a DomainParticipant with one DDS publisher and subscriber, and the topics its writers and readers
// share. Deleting it deletes every entity it contains, so no shared-memory files are left behind.
// Thread-safe.
class Participant {
 public:
  explicit Participant(const ParticipantOptions& options);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  const std::string& name() const { return name_; }
  int domain() const { return domain_; }
  const std::string& profile_file() const { return profile_file_; }
  // The security directory and identity in use ("" without security).
  const std::string& security_dir() const { return security_dir_; }
  const std::string& identity() const { return identity_; }

  eprosima::fastdds::dds::DomainParticipant* raw() const { return participant_; }
  eprosima::fastdds::dds::Publisher* publisher() const { return publisher_; }
  eprosima::fastdds::dds::Subscriber* subscriber() const { return subscriber_; }

  // The topic `name` of type `type_name`, created on first use (and its type registered). std::logic_error
  // when the topic exists with another type.
  eprosima::fastdds::dds::Topic* AcquireTopic(const std::string& name, const std::string& type_name,
                                              const std::function<eprosima::fastdds::dds::TopicDataType*()>& make_type);
  // Drops one reference to a topic; the last one deletes it.
  void ReleaseTopic(eprosima::fastdds::dds::Topic* topic);

  // QoS of a data_writer / data_reader profile of the loaded XML. InputError naming the profile file and
  // the profile when it is missing.
  eprosima::fastdds::dds::DataWriterQos WriterQos(const std::string& profile) const;
  eprosima::fastdds::dds::DataReaderQos ReaderQos(const std::string& profile) const;

 private:
  struct TopicEntry {
    eprosima::fastdds::dds::Topic* topic = nullptr;
    std::string type_name;
    int refs = 0;
  };

  std::string name_;
  int domain_;
  std::string profile_file_;
  std::string security_dir_, identity_;
  eprosima::fastdds::dds::DomainParticipant* participant_ = nullptr;
  eprosima::fastdds::dds::Publisher* publisher_ = nullptr;
  eprosima::fastdds::dds::Subscriber* subscriber_ = nullptr;
  mutable std::mutex mutex_;
  std::map<std::string, TopicEntry> topics_;
};

}  // namespace ralc::dds
