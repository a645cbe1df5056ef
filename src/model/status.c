/* status.c -- names of the status codes and of the solve methods. */
#include "model_impl.h"

const char *somac_strerror(int status)
{
    switch (status) {
    case SOMAC_OK: return "ok";
    case SOMAC_EINVAL: return "invalid argument";
    case SOMAC_ENOCONV: return "solver did not converge";
    case SOMAC_EDESIGN: return "impossible design";
    case SOMAC_ENOMEM: return "out of memory";
    default: return "unknown status";
    }
}

const char *somac_method_name(int method)
{
    switch (method) {
    case SOMAC_METHOD_DIRECT: return "direct";
    case SOMAC_METHOD_NEWTON: return "newton";
    case SOMAC_METHOD_HYBRID: return "hybridsj";
    case SOMAC_METHOD_CONTINUATION: return "continuation";
    default: return "none";
    }
}
