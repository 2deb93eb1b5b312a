/*
 * The chapter's three demo programs, transcribed from the listings of chapter 5 ("Ejemplo
 * Utilizando OpenGL"): ejes(), iluminacion(), puntos(), myShadowMatrix() and the three
 * OglWindowOglPaint() bodies are the book's, call for call, vertex for vertex, in the book's
 * order. Run headless, this is an independent literal run of the chapter against which
 * shadelab's gl and legacy backends are compared (tests/test_chapter_literal.py). Nothing in
 * it comes from shadelab's Python: where the two disagree, one of them is wrong.
 *
 * Lines that are not the book's, and why:
 *  - The C++Builder form (TForm1, OglWindow, the OglCamera class) becomes plain functions:
 *    OglWindowOglCreate -> create(), OglWindowOglResize -> resize(), the three
 *    OglWindowOglPaint -> paint_esfera(), paint_sombra(), paint_especular(). The listing does
 *    not show OglCamera: Camera.OglPerspectiveTransformation() becomes
 *    gluPerspective(45, W/H, 0.1, 100) and Camera.OglViewTransformation() becomes gluLookAt with
 *    the eye each of shadelab's scene files names (camera_eye below).
 *  - The values the listing uses but never prints (ambientLight, diffuseLight, lightPos,
 *    specref1, specref2, SIZEFLOOR, HEIGHTFLOOR, floor_normal, floor_equation) are the OpenGL
 *    SuperBible's, which the demos derive from; they are defined at the top.
 *  - The GUI becomes the command line: the x, y, z scrollbars (lightPos), angulo, the "Brillo"
 *    slider, the "Especular" box and the flag `l`. The listing never shows where GL_LIGHTING is
 *    first enabled: key_l() below, standing in for the key that toggles `l`, enables it when
 *    l == 1 and disables it otherwise.
 *  - shadelab's own switches that the book does not have: the sphere's slices and stacks
 *    (the book's 50, 50 by default; puntos() keeps its literal 50, 50), and leaving out ejes()
 *    (axes) or puntos() (marker).
 *  - GLUT's window becomes an OSMesa buffer, or with "fbo" a framebuffer object (as shadelab
 *    draws), read back with glReadPixels; main() and its argument parsing are not the book's.
 *  - With "mesh=FILE", a mesh takes the place of the red gluSphere(Sphere, 1, slices, stacks) in
 *    paint_esfera() and paint_sombra() (its shadow pass too): malla() draws the triangles FILE
 *    lists, glBegin(GL_TRIANGLES) with a glNormal3f before each glVertex3f. FILE is text: the
 *    number of triangles, then for each corner "nx ny nz x y z". The test that writes it
 *    (tests/test_meshes_literal.py) parses the mesh file and computes the normals itself.
 *
 * usage: chapter SCENE W H ANGLE LX LY LZ BRILLO ESPECULAR L AXES MARKER SLICES STACKS OUT [fbo]
 *                [mesh=FILE]
 *   SCENE: 0 sphere (paint_esfera), 1 shadow (paint_sombra), 2 specular (paint_especular).
 *   Writes W*H RGBA bytes, bottom row first.
 */
#define GL_GLEXT_PROTOTYPES
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/glu.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* ---- values the listing uses and does not print (OpenGL SuperBible) ------------------- */
#define SIZEFLOOR 4.0f
#define HEIGHTFLOOR -1.5f
GLfloat ambientLight[] = {0.3f, 0.3f, 0.3f, 1.0f};
GLfloat diffuseLight[] = {0.7f, 0.7f, 0.7f, 1.0f};
GLfloat lightPos[] = {5.0f, 5.0f, 5.0f, 1.0f};
GLfloat specref1[] = {1.0f, 1.0f, 1.0f, 1.0f};
GLfloat specref2[] = {0.0f, 0.0f, 0.0f, 1.0f};
GLfloat floor_normal[] = {0.0f, 1.0f, 0.0f};
GLfloat floor_equation[] = {0.0f, 1.0f, 0.0f, -(HEIGHTFLOOR + 0.01f)};

/* ---- the form's state: scrollbars, slider, box, flag; shadelab's switches --------------- */
GLUquadricObj *Sphere, *spot;
GLfloat angulo = 0.0f;
int l = 1, Especular = 1, Brillo = 64;
int ver_ejes = 1, ver_puntos = 1, slices = 50, stacks = 50;
static const double camera_eye[3][3] = {{3.0, 2.5, 6.0}, {2.0, 6.0, 12.0}, {4.0, 3.0, 9.0}};
static int escena;
static int mesh_corners = 0;       /* not the book's: a mesh in the sphere's place (mesh=FILE) */
static GLfloat *mesh_data = NULL;  /* 6 floats per corner: nx ny nz x y z */

/* ---- not the book's: the mesh in the sphere's place ------------------------------------- */

static int leer_malla(const char *path)
{
    FILE *f = fopen(path, "r");
    int triangles;
    if (!f || fscanf(f, "%d", &triangles) != 1 || triangles <= 0) return 0;
    mesh_corners = 3 * triangles;
    mesh_data = malloc(sizeof(GLfloat) * 6 * mesh_corners);
    for (int i = 0; i < 6 * mesh_corners; i++)
        if (fscanf(f, "%f", &mesh_data[i]) != 1) return 0;
    fclose(f);
    return 1;
}

static void malla(void)
{
    glBegin(GL_TRIANGLES);
    for (int i = 0; i < mesh_corners; i++) {
        glNormal3f(mesh_data[6 * i], mesh_data[6 * i + 1], mesh_data[6 * i + 2]);
        glVertex3f(mesh_data[6 * i + 3], mesh_data[6 * i + 4], mesh_data[6 * i + 5]);
    }
    glEnd();
}

/* ---- the book's functions, as printed --------------------------------------------------- */

void ejes(void)
{
    glColor3f(0.4f, 0.4f, 0.4f);
    glBegin(GL_LINES);
        glVertex3f(5.0f,0.0f, 0.0f);
        glVertex3f(-5.0f,0.0f, 0.0f);
    glEnd();

    glBegin(GL_LINES);
        glVertex3f(0.0f,5.0f, 0.0f);
        glVertex3f(0.0f,-5.0f, 0.0f);
    glEnd();

    glBegin(GL_LINES);
        glVertex3f(0.0f,0.0f, 5.0f);
        glVertex3f(0.0f,0.0f, -5.0f);
    glEnd();

    glBegin(GL_TRIANGLES);
        glVertex3f(5.0f,0.0f,0.0f);
        glVertex3f(4.7f,0.1f,0.0f);
        glVertex3f(4.7f,-0.1,0.0);
    glEnd();
    glBegin(GL_TRIANGLES);
        glVertex3f(0.0f,5.0f,0.0f);
        glVertex3f(-0.1f,4.7f,0.0f);
        glVertex3f(0.1f,4.7f,0.0f);
    glEnd();
    glBegin(GL_TRIANGLES);
        glVertex3f(0.0f,0.0f,-5.0f);
        glVertex3f(0.0f,0.1f,-4.7f);
        glVertex3f(0.0f,-0.1f,-4.7f);
    glEnd();
}

void iluminacion(void)
{
    glEnable(GL_DEPTH_TEST);
    glFrontFace(GL_CCW);
    glLightfv(GL_LIGHT0, GL_AMBIENT, ambientLight);
    glLightfv(GL_LIGHT0, GL_DIFFUSE, diffuseLight);
    glLightfv(GL_LIGHT0, GL_POSITION, lightPos);
    glEnable(GL_LIGHT0);
    glEnable(GL_COLOR_MATERIAL);
    glColorMaterial(GL_FRONT, GL_AMBIENT_AND_DIFFUSE);
    glClearColor(0.0f, 0.0f, 0.0f, 1.0f );
}

void puntos(void)
{
    glPushMatrix();
    glColor3f(1.0f, 1.0f, 1.0f);
    glTranslatef( lightPos[0],lightPos[1], lightPos[2]);
    gluQuadricDrawStyle(Sphere, GLU_FILL);
    gluQuadricNormals(Sphere, GLU_SMOOTH);
    gluSphere(Sphere, 0.1, 50, 50);
    glPopMatrix();
}

void myShadowMatrix(float ground[4], float light[4])
{
    float dot;
    float shadowMat[4][4];

    dot = ground[0] * light[0] +
        ground[1] * light[1] +
        ground[2] * light[2] +
        ground[3] * light[3];

    shadowMat[0][0] = dot - light[0] * ground[0];
    shadowMat[1][0] = 0.0 - light[0] * ground[1];
    shadowMat[2][0] = 0.0 - light[0] * ground[2];
    shadowMat[3][0] = 0.0 - light[0] * ground[3];

    shadowMat[0][1] = 0.0 - light[1] * ground[0];
    shadowMat[1][1] = dot - light[1] * ground[1];
    shadowMat[2][1] = 0.0 - light[1] * ground[2];
    shadowMat[3][1] = 0.0 - light[1] * ground[3];

    shadowMat[0][2] = 0.0 - light[2] * ground[0];
    shadowMat[1][2] = 0.0 - light[2] * ground[1];
    shadowMat[2][2] = dot - light[2] * ground[2];
    shadowMat[3][2] = 0.0 - light[2] * ground[3];

    shadowMat[0][3] = 0.0 - light[3] * ground[0];
    shadowMat[1][3] = 0.0 - light[3] * ground[1];
    shadowMat[2][3] = 0.0 - light[3] * ground[2];
    shadowMat[3][3] = dot - light[3] * ground[3];

    glMultMatrixf((const GLfloat *) shadowMat);
}

/* OglWindowOglCreate (the x, y, z scrollbar positions are set by main) */
void create(void)
{
    glShadeModel(GL_SMOOTH);
    glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
    glClearDepth(1.0f);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    glHint(GL_PERSPECTIVE_CORRECTION_HINT, GL_NICEST);
    Sphere = gluNewQuadric();
    spot = gluNewQuadric();
}

/* OglWindowOglResize: Camera.OglPerspectiveTransformation() -> gluPerspective (not the book's) */
void resize(int width, int height)
{
    glViewport(0,0,width,height);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    gluPerspective(45.0, (GLdouble) width / (GLdouble) height, 0.1, 100.0);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
}

/* Camera.OglViewTransformation() -> gluLookAt (not the book's) */
static void view_transformation(void)
{
    const double *e = camera_eye[escena];
    gluLookAt(e[0], e[1], e[2], 0.0, 0.0, 0.0, 0.0, 1.0, 0.0);
}

/* the key that toggles `l` (not in the listing): where GL_LIGHTING is switched */
static void key_l(void)
{
    if (l == 1) glEnable(GL_LIGHTING); else glDisable(GL_LIGHTING);
}

/* the first demo: the red sphere, the axes and the light's marker */
void paint_esfera(void)
{
    glPushMatrix();
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    view_transformation();
    iluminacion();
    glRotatef(angulo,1,1,0);
    //  ESFERA

    glPushMatrix();
        glColor3f(1.0f, 0.0f, 0.0f);
        gluQuadricDrawStyle(Sphere, GLU_FILL);
        gluQuadricNormals(Sphere, GLU_SMOOTH);
        if (mesh_corners) malla(); else
        gluSphere(Sphere, 1, slices, stacks);
    glPopMatrix();
    if (ver_ejes) ejes();
    if(l==1 && ver_puntos) puntos();
    glPopMatrix();
}

/* the second demo: the floor and the sphere's projected shadow */
void paint_sombra(void)
{
    glPushMatrix();
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    view_transformation();
    iluminacion();
    glRotatef(angulo,1,1,0);
    glPushMatrix();
    glColor3f(1.0f, 0.0f, 0.0f);
    gluQuadricDrawStyle(Sphere, GLU_FILL);
    gluQuadricNormals(Sphere, GLU_SMOOTH);
    if (mesh_corners) malla(); else
    gluSphere(Sphere, 1, slices, stacks);
    glBegin(GL_QUADS);
    glColor3f(0.0f, 0.0f, 1.0f);
    // Indicamos la normal de suelo para la iluminación
    glNormal3fv(floor_normal);
    glVertex3f(-SIZEFLOOR,HEIGHTFLOOR,-SIZEFLOOR);
        glVertex3f(SIZEFLOOR,HEIGHTFLOOR,-SIZEFLOOR);
        glVertex3f(SIZEFLOOR,HEIGHTFLOOR,SIZEFLOOR);
        glVertex3f(-SIZEFLOOR,HEIGHTFLOOR,SIZEFLOOR);
    glEnd();

// aquí proyección de sombra
if(l==1){
    glDisable(GL_LIGHTING);
    glColor4f(0.0,0.0,0.0,0.9);
    myShadowMatrix(floor_equation,lightPos);
    if (mesh_corners) malla(); else
    gluSphere(Sphere, 1, slices, stacks);
    glEnable(GL_LIGHTING);
}

glPopMatrix();
if (ver_ejes) ejes();
if(l==1 && ver_puntos) puntos();
glPopMatrix();
}

/* the third demo: the large specular sphere, "Especular" and "Brillo" */
void paint_especular(void)
{
    glPushMatrix();
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    view_transformation();
    if (l==1 )  iluminacion();

//    Todos los materiales siguientes tienen reflexión especular completa
//    con alto brillo
    glMaterialfv(GL_FRONT, GL_SPECULAR, specref2);
    glMateriali(GL_FRONT, GL_SHININESS,0);
    if(Especular){
        glMaterialfv(GL_FRONT, GL_SPECULAR, specref1);
        glMateriali(GL_FRONT, GL_SHININESS,Brillo);
    }
    glRotatef(angulo,1,1,0);
//    ESFERA

    glPushMatrix();
        glColor3f(1.0f, 0.0f, 0.0f);
        gluQuadricDrawStyle(Sphere, GLU_FILL);
        gluQuadricNormals(Sphere, GLU_SMOOTH);
        gluSphere(Sphere, 2.5, slices, stacks);
    glPopMatrix();
        if (ver_ejes) ejes();
        if(l==1 && ver_puntos) puntos();
        glPopMatrix();
}

/* ---- not the book's: a headless window and the command line ---------------------------- */

int main(int argc, char **argv)
{
    int fbo = 0;
    for (int i = 16; i < argc; i++) {
        if (strcmp(argv[i], "fbo") == 0) fbo = 1;
        else if (strncmp(argv[i], "mesh=", 5) == 0) {
            if (!leer_malla(argv[i] + 5)) { fprintf(stderr, "chapter: cannot read %s\n", argv[i] + 5); return 2; }
        } else argc = 0;
    }
    if (argc < 16) {
        fprintf(stderr, "usage: chapter SCENE W H ANGLE LX LY LZ BRILLO ESPECULAR L AXES MARKER "
                        "SLICES STACKS OUT [fbo] [mesh=FILE]\n");
        return 2;
    }
    escena = atoi(argv[1]);
    int w = atoi(argv[2]), h = atoi(argv[3]);
    angulo = (GLfloat) atof(argv[4]);
    lightPos[0] = (GLfloat) atof(argv[5]);       /* x->Position, y->Position, z->Position */
    lightPos[1] = (GLfloat) atof(argv[6]);
    lightPos[2] = (GLfloat) atof(argv[7]);
    Brillo = atoi(argv[8]);
    Especular = atoi(argv[9]);
    l = atoi(argv[10]);
    ver_ejes = atoi(argv[11]);
    ver_puntos = atoi(argv[12]);
    slices = atoi(argv[13]);
    stacks = atoi(argv[14]);
    if (escena < 0 || escena > 2) return 2;
    unsigned char *buffer = malloc((size_t) w * h * 4);
    OSMesaContext ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, NULL);
    if (!buffer || !ctx || !OSMesaMakeCurrent(ctx, buffer, GL_UNSIGNED_BYTE, w, h)) {
        fprintf(stderr, "chapter: OSMesa context failed\n");
        return 1;
    }
    if (fbo) {
        GLuint fb, rb[2];
        glGenFramebuffers(1, &fb);
        glBindFramebuffer(GL_FRAMEBUFFER, fb);
        glGenRenderbuffers(2, rb);
        glBindRenderbuffer(GL_RENDERBUFFER, rb[0]);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb[0]);
        glBindRenderbuffer(GL_RENDERBUFFER, rb[1]);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb[1]);
    }
    create();
    resize(w, h);
    key_l();
    if (escena == 0) paint_esfera();
    if (escena == 1) paint_sombra();
    if (escena == 2) paint_especular();
    glFinish();
    if (fbo) {
        glPixelStorei(GL_PACK_ALIGNMENT, 1);
        glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, buffer);
    }
    FILE *f = fopen(argv[15], "wb");
    if (!f || fwrite(buffer, 4, (size_t) w * h, f) != (size_t) w * h) return 1;
    fclose(f);
    OSMesaDestroyContext(ctx);
    return 0;
}
