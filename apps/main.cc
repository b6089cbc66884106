// mstep: reactive stepping of a pushed humanoid, from the command line.
#include <csignal>

#include "commands.h"

int main(int argc, char** argv) {
  // A helper that stops reading (ffmpeg, gnuplot) fails the write, which is
  // then reported, rather than ending the program. Python does the same.
  std::signal(SIGPIPE, SIG_IGN);
  return mstep::CliMain(argc, argv);
}
