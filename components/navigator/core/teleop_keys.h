#pragma once

// The keyboard of `ralc teleop`: what each key does to the velocity the tool streams to the navigator
// (which clamps it to the robot's limits). Like teleop_twist_keyboard, a motion key sets a velocity that
// stays until another key changes it; the navigator stops the robot on its own when the stream ends.
//
//   w forward    x backward    a turn left    d turn right    q forward-left    e forward-right
//   s or space   stop          + / -          speeds x1.1 / x0.9
//   !            e-stop (latched; `ralc ctl estop --clear` releases it)
//   Ctrl-C, Ctrl-D (or the end of a piped input)   quit
//
// Pure: no terminal, no DDS.

#include <string>

#include "components/navigator/core/navigator.h"

namespace ralc::navigator {

class TeleopKeys {
 public:
  enum class Action { kNone, kMove, kStop, kSpeed, kEstop, kQuit };

  TeleopKeys(double speed_m_s, double turn_rad_s) : speed_(speed_m_s), turn_(turn_rad_s) {}

  // One key; updates command() for kMove, kStop and kSpeed (a new speed applies to the current motion).
  Action Press(char key);

  const Command& command() const { return command_; }
  double speed() const { return speed_; }
  double turn() const { return turn_; }
  static std::string Help();

 private:
  void Apply();

  double speed_, turn_;
  int forward_ = 0, left_ = 0;  // -1, 0, 1
  Command command_;
};

}  // namespace ralc::navigator
