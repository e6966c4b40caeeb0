#include "components/navigator/core/teleop_keys.h"

namespace ralc::navigator {

TeleopKeys::Action TeleopKeys::Press(char key) {
  switch (key) {
    case 'w': forward_ = 1, left_ = 0; break;
    case 'x': forward_ = -1, left_ = 0; break;
    case 'a': forward_ = 0, left_ = 1; break;
    case 'd': forward_ = 0, left_ = -1; break;
    case 'q': forward_ = 1, left_ = 1; break;
    case 'e': forward_ = 1, left_ = -1; break;
    case 's':
    case ' ':
      forward_ = 0, left_ = 0;
      Apply();
      return Action::kStop;
    case '+':
    case '=':
    case '-': {
      const double f = key == '-' ? 0.9 : 1.1;
      speed_ *= f;
      turn_ *= f;
      Apply();
      return Action::kSpeed;
    }
    case '!':
      forward_ = 0, left_ = 0;
      Apply();
      return Action::kEstop;
    case 0x03:  // Ctrl-C in raw mode
    case 0x04:  // Ctrl-D
      forward_ = 0, left_ = 0;
      Apply();
      return Action::kQuit;
    default: return Action::kNone;
  }
  Apply();
  return Action::kMove;
}

void TeleopKeys::Apply() {
  command_.v = forward_ * speed_;
  command_.w = left_ * turn_;
}

std::string TeleopKeys::Help() {
  return "  w forward   x backward   a turn left   d turn right   q forward-left   e forward-right\n"
         "  s or space stop   + / - speeds x1.1 / x0.9   ! e-stop   Ctrl-C or Ctrl-D quit";
}

}  // namespace ralc::navigator
