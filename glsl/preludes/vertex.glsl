// The vertex stage: the shading chunks, which serve both stages (gouraud_shading, ...), test this
#define VERTEX_STAGE
