/* Deliberately not core-clean: the nm check must reject it (malloc, free, sqrt, printf).
 * The heap block leaves the function, so the optimiser cannot elide malloc (it did
 * when the block lived and died inside one function, and the check then saw no malloc). */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

double *nm_bad_alloc(double x);
void nm_bad_release(double *p);

double *nm_bad_alloc(double x)
{
    double *p = malloc(sizeof *p);
    if (p) {
        *p = sqrt(x);
        printf("%f\n", *p);
    }
    return p;
}

void nm_bad_release(double *p)
{
    free(p);
}
