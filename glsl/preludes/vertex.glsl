// The vertex stage: chunks that serve both stages (gouraud_shading, phong_shading) test this
#define VERTEX_STAGE
