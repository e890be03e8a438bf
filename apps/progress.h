#pragma once
// Progress for long work, on stderr: one updating line on a terminal, a line per 10 % otherwise
// (logs and CI stay readable).

#include <cstdio>
#include <string>

#include <unistd.h>

namespace whirl::apps {

class Progress {
 public:
  Progress(std::string what, int total)
      : what_(std::move(what)), total_(total), tty_(isatty(fileno(stderr)) != 0) {}
  void Update(int done) {
    if (tty_) {
      std::fprintf(stderr, "\r%s: %d/%d", what_.c_str(), done, total_);
      if (done == total_) std::fprintf(stderr, "\n");
    } else if (total_ > 0 && (done == total_ || (done * 10 / total_) != (last_ * 10 / total_))) {
      std::fprintf(stderr, "%s: %d/%d\n", what_.c_str(), done, total_);
    }
    last_ = done;
  }

 private:
  std::string what_;
  int total_;
  bool tty_;
  int last_ = 0;
};

}  // namespace whirl::apps
