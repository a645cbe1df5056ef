/* png.h -- grey PNG images into an output directory (stb_image_write). */
#ifndef SOMAC_PNG_H
#define SOMAC_PNG_H

#include "outdir.h"

/* Write the w x h grey image as NAME in o; 0 or an exit code. */
int png_write_grey(outdir *o, const char *name, const unsigned char *img, int w, int h);

#endif
