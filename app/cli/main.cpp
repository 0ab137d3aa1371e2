// lapar: augmented-reality overlays for laparoscopic training video.
#include "app/cli/commands.h"

int main(int argc, char** argv) { return lapar::runLapar(argc, argv); }
