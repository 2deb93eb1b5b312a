// The fragment stage: the shading chunks, which serve both stages (gouraud_shading, ...), test this
#define FRAGMENT_STAGE
