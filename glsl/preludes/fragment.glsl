// The fragment stage: chunks that serve both stages (gouraud_shading, phong_shading) test this
#define FRAGMENT_STAGE
