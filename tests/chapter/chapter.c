/*
 * The chapter's three demo programs, as written, with GLUT's window replaced by an OSMesa
 * buffer: an independent literal run of the chapter's code, against which shadelab's legacy
 * backend (Python, PyOpenGL) is compared (tests/test_chapter_literal.py).
 *
 * usage: chapter SCENE W H ANGLE LX LY LZ BRILLO ESPECULAR LIGHTING AXES MARKER OUT.rgba [fbo]
 *   SCENE: 0 sphere, 1 shadow, 2 specular. Writes W*H RGBA bytes, bottom row first.
 *   With "fbo" it draws into a framebuffer object (as shadelab does) instead of the OSMesa
 *   window buffer that stands in for GLUT's window.
 * Values the listing leaves unstated follow the OpenGL SuperBible examples (see the TOML files
 * in src/shadelab/scenes/); the arrowheads of ejes() use shadelab's assumed size.
 */
#define GL_GLEXT_PROTOTYPES
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/glu.h>
#include <stdio.h>
#include <stdlib.h>

#define HEIGHTFLOOR -1.5f
#define SIZEFLOOR 4.0f

static int escena, iluminar = 1, ver_ejes = 1, ver_puntos = 1, especular = 1;
static GLfloat angulo = 0.0f, brillo = 64.0f;
static GLfloat lightPos[4] = {5.0f, 5.0f, 5.0f, 1.0f};
static GLfloat ambientLight[] = {0.3f, 0.3f, 0.3f, 1.0f};
static GLfloat diffuseLight[] = {0.7f, 0.7f, 0.7f, 1.0f};
static GLfloat specular[] = {1.0f, 1.0f, 1.0f, 1.0f};
static GLfloat specref1[] = {1.0f, 1.0f, 1.0f, 1.0f};
static GLfloat specref2[] = {0.0f, 0.0f, 0.0f, 1.0f};
static GLUquadricObj *q;

void myShadowMatrix(GLfloat ground[4], GLfloat light[4])
{
    GLfloat dot, shadowMat[4][4];
    dot = ground[0] * light[0] + ground[1] * light[1] + ground[2] * light[2] + ground[3] * light[3];
    shadowMat[0][0] = dot - light[0] * ground[0];
    shadowMat[1][0] = 0.f - light[0] * ground[1];
    shadowMat[2][0] = 0.f - light[0] * ground[2];
    shadowMat[3][0] = 0.f - light[0] * ground[3];
    shadowMat[0][1] = 0.f - light[1] * ground[0];
    shadowMat[1][1] = dot - light[1] * ground[1];
    shadowMat[2][1] = 0.f - light[1] * ground[2];
    shadowMat[3][1] = 0.f - light[1] * ground[3];
    shadowMat[0][2] = 0.f - light[2] * ground[0];
    shadowMat[1][2] = 0.f - light[2] * ground[1];
    shadowMat[2][2] = dot - light[2] * ground[2];
    shadowMat[3][2] = 0.f - light[2] * ground[3];
    shadowMat[0][3] = 0.f - light[3] * ground[0];
    shadowMat[1][3] = 0.f - light[3] * ground[1];
    shadowMat[2][3] = 0.f - light[3] * ground[2];
    shadowMat[3][3] = dot - light[3] * ground[3];
    glMultMatrixf((const GLfloat *) shadowMat);
}

void iluminacion(void)
{
    glLightfv(GL_LIGHT0, GL_AMBIENT, ambientLight);
    glLightfv(GL_LIGHT0, GL_DIFFUSE, diffuseLight);
    glLightfv(GL_LIGHT0, GL_SPECULAR, specular);
    glLightfv(GL_LIGHT0, GL_POSITION, lightPos);
    glEnable(GL_LIGHT0);
    glEnable(GL_COLOR_MATERIAL);
    glColorMaterial(GL_FRONT, GL_AMBIENT_AND_DIFFUSE);
    if (escena == 2) {
        if (especular) {
            glMaterialfv(GL_FRONT, GL_SPECULAR, specref1);
            glMateriali(GL_FRONT, GL_SHININESS, (int) brillo);
        } else {
            glMaterialfv(GL_FRONT, GL_SPECULAR, specref2);
            glMateriali(GL_FRONT, GL_SHININESS, 0);
        }
    }
    if (iluminar) glEnable(GL_LIGHTING); else glDisable(GL_LIGHTING);
}

void ejes(void)
{
    glColor3f(0.4f, 0.4f, 0.4f);
    glBegin(GL_LINES);
    glVertex3f(-5.0f, 0.0f, 0.0f); glVertex3f(5.0f, 0.0f, 0.0f);
    glVertex3f(0.0f, -5.0f, 0.0f); glVertex3f(0.0f, 5.0f, 0.0f);
    glVertex3f(0.0f, 0.0f, -5.0f); glVertex3f(0.0f, 0.0f, 5.0f);
    glEnd();
    glBegin(GL_TRIANGLES);
    glVertex3f(5.0f, 0.0f, 0.0f); glVertex3f(4.75f, 0.1f, 0.0f); glVertex3f(4.75f, -0.1f, 0.0f);
    glVertex3f(0.0f, 5.0f, 0.0f); glVertex3f(-0.1f, 4.75f, 0.0f); glVertex3f(0.1f, 4.75f, 0.0f);
    glVertex3f(0.0f, 0.0f, 5.0f); glVertex3f(0.0f, 0.1f, 4.75f); glVertex3f(0.0f, -0.1f, 4.75f);
    glEnd();
}

void puntos(void)
{
    glPushMatrix();
    glTranslatef(lightPos[0], lightPos[1], lightPos[2]);
    glColor3f(1.0f, 1.0f, 1.0f);
    gluSphere(q, 0.1, 50, 50);
    glPopMatrix();
}

void suelo(void)
{
    glColor3f(0.0f, 0.0f, 1.0f);
    glBegin(GL_QUADS);
    glNormal3f(0.0f, 1.0f, 0.0f);
    glVertex3f(-SIZEFLOOR, HEIGHTFLOOR, SIZEFLOOR);
    glVertex3f(SIZEFLOOR, HEIGHTFLOOR, SIZEFLOOR);
    glVertex3f(SIZEFLOOR, HEIGHTFLOOR, -SIZEFLOOR);
    glVertex3f(-SIZEFLOOR, HEIGHTFLOOR, -SIZEFLOOR);
    glEnd();
}

void display(void)
{
    GLfloat floor_equation[4] = {0.0f, 1.0f, 0.0f, -(HEIGHTFLOOR + 0.01f)};
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glLoadIdentity();
    if (escena == 0) gluLookAt(3.0, 2.5, 6.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0);
    if (escena == 1) gluLookAt(2.0, 6.0, 12.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0);
    if (escena == 2) gluLookAt(4.0, 3.0, 9.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0);
    iluminacion();
    glRotatef(angulo, 1.0f, 1.0f, 0.0f);
    glColor3f(1.0f, 0.0f, 0.0f);
    gluSphere(q, escena == 2 ? 2.5 : 1.0, 50, 50);
    if (escena == 1) {
        suelo();
        if (iluminar) {
            glDisable(GL_LIGHTING);
            glColor4f(0.0f, 0.0f, 0.0f, 0.9f);
            glPushMatrix();
            myShadowMatrix(floor_equation, lightPos);
            gluSphere(q, 1.0, 50, 50);
            glPopMatrix();
            glEnable(GL_LIGHTING);
        }
    }
    if (ver_ejes) ejes();
    if (iluminar && ver_puntos) puntos();
    glFinish();
}

void reshape(int w, int h)
{
    glViewport(0, 0, w, h);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    gluPerspective(45.0, (GLdouble) w / (GLdouble) h, 0.1, 100.0);
    glMatrixMode(GL_MODELVIEW);
}

void init(void)
{
    glShadeModel(GL_SMOOTH);
    glClearColor(0.0f, 0.0f, 0.0f, 1.0f);
    glClearDepth(1.0);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    q = gluNewQuadric();
}

int main(int argc, char **argv)
{
    if (argc != 14 && argc != 15) {
        fprintf(stderr, "usage: chapter SCENE W H ANGLE LX LY LZ BRILLO ESPECULAR LIGHTING AXES MARKER OUT [fbo]\n");
        return 2;
    }
    escena = atoi(argv[1]);
    int w = atoi(argv[2]), h = atoi(argv[3]);
    angulo = (GLfloat) atof(argv[4]);
    lightPos[0] = (GLfloat) atof(argv[5]);
    lightPos[1] = (GLfloat) atof(argv[6]);
    lightPos[2] = (GLfloat) atof(argv[7]);
    brillo = (GLfloat) atof(argv[8]);
    especular = atoi(argv[9]);
    iluminar = atoi(argv[10]);
    ver_ejes = atoi(argv[11]);
    ver_puntos = atoi(argv[12]);
    unsigned char *buffer = malloc((size_t) w * h * 4);
    OSMesaContext ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, NULL);
    if (!ctx || !OSMesaMakeCurrent(ctx, buffer, GL_UNSIGNED_BYTE, w, h)) {
        fprintf(stderr, "chapter: OSMesa context failed\n");
        return 1;
    }
    if (argc == 15) {
        GLuint fbo, rb[2];
        glGenFramebuffers(1, &fbo);
        glBindFramebuffer(GL_FRAMEBUFFER, fbo);
        glGenRenderbuffers(2, rb);
        glBindRenderbuffer(GL_RENDERBUFFER, rb[0]);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb[0]);
        glBindRenderbuffer(GL_RENDERBUFFER, rb[1]);
        glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
        glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb[1]);
    }
    init();
    reshape(w, h);
    display();
    if (argc == 15) {
        glPixelStorei(GL_PACK_ALIGNMENT, 1);
        glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, buffer);
    }
    FILE *f = fopen(argv[13], "wb");
    if (!f || fwrite(buffer, 4, (size_t) w * h, f) != (size_t) w * h) return 1;
    fclose(f);
    OSMesaDestroyContext(ctx);
    return 0;
}
