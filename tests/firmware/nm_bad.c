/* Deliberately not core-clean: the nm check must reject it (malloc, sqrt, printf). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

double nm_bad(double x)
{
    double *p = malloc(sizeof *p);
    double r;
    *p = sqrt(x);
    printf("%f\n", *p);
    r = *p;
    free(p);
    return r;
}
