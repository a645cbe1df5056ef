/* ini.h for the WebAssembly build only (SOMAC_WASM): the declarations of
 * inih r55 (Debian libinih-dev 55) that src/io/design_file.c uses, served by
 * web/ini_compat.c.  Handler without line numbers, as Debian builds it. */
#ifndef SOMAC_WEB_INI_H
#define SOMAC_WEB_INI_H
typedef int (*ini_handler)(void *user, const char *section, const char *name,
                           const char *value);
typedef char *(*ini_reader)(char *str, int num, void *stream);
int ini_parse_stream(ini_reader reader, void *stream, ini_handler handler, void *user);
#endif
