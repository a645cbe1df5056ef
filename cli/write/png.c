/* png.c -- grey PNG images through stb_image_write (libstb-dev), written
 * through outdir_open() so they are part of the all-or-nothing output. */
#include <stdio.h>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-prototypes"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wunused-function"
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STBI_WRITE_NO_STDIO
#include <stb/stb_image_write.h>
#pragma GCC diagnostic pop

#include "diag.h"
#include "png.h"

static void to_file(void *ctx, void *data, int size)
{
    if (size > 0)
        fwrite(data, 1, (size_t)size, (FILE *)ctx);
}

int png_write_grey(outdir *o, const char *name, const unsigned char *img, int w, int h)
{
    FILE *f = outdir_open(o, name);
    if (!f)
        return EXIT_IO;
    int ok = stbi_write_png_to_func(to_file, f, w, h, 1, img, w);
    int rc = outdir_close(o, f, name);
    if (!ok) {
        outdir_error(o, "%s: the PNG could not be encoded", name);
        return EXIT_IO;
    }
    return rc;
}
