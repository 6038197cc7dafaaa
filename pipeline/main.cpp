#include "pipeline/commands.h"

int main(int argc, char** argv) { return hm::pipeline::Main(argc, argv); }
