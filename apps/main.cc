// mstep: reactive stepping of a pushed humanoid, from the command line.
#include "commands.h"

int main(int argc, char** argv) { return mstep::CliMain(argc, argv); }
