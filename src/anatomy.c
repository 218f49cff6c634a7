/*
 * anatomy.c - bone roles from bone names and their default stiffness
 * (anatomy.h has the table and the reasons).
 */
#include "amcik/anatomy.h"

#include <ctype.h>
#include <stddef.h>
#include <string.h>

typedef struct role_words {
    amcik_bone_role role;
    const char *words[7];
} role_words;

/* In the order the names are tried: fingers before hand (LeftHandIndex1),
 * toes before foot. */
static const role_words table[] = {
    {AMCIK_ROLE_FINGERS, {"finger", "thumb", "index", "middle", "ring", "pinky", NULL}},
    {AMCIK_ROLE_TOES, {"toe", NULL}},
    {AMCIK_ROLE_WRIST, {"wrist", NULL}},
    {AMCIK_ROLE_HAND, {"hand", NULL}},
    {AMCIK_ROLE_NECK, {"neck", NULL}},
    {AMCIK_ROLE_HEAD, {"head", NULL}},
    {AMCIK_ROLE_CLAVICLE, {"clavicle", "shoulder", "collar", NULL}},
    {AMCIK_ROLE_SPINE, {"spine", "back", "thorax", "chest", "abdomen", "torso", NULL}},
    {AMCIK_ROLE_FOOT, {"foot", "ankle", NULL}},
};

amcik_bone_role amcik_bone_role_of(const char *name)
{
    char lower[128];
    size_t n = 0;
    for (; name[n] && n + 1 < sizeof lower; n++)
        lower[n] = (char)tolower((unsigned char)name[n]);
    lower[n] = '\0';
    for (size_t r = 0; r < sizeof table / sizeof table[0]; r++)
        for (int k = 0; table[r].words[k]; k++)
            if (strstr(lower, table[r].words[k]))
                return table[r].role;
    return AMCIK_ROLE_FREE;
}

const char *amcik_bone_role_name(amcik_bone_role role)
{
    static const char *const names[] = {"free", "fingers", "toes",     "wrist", "hand",
                                        "neck", "head",    "clavicle", "spine", "foot"};
    return (size_t)role < sizeof names / sizeof names[0] ? names[role] : "free";
}

double amcik_role_stiffness(amcik_bone_role role)
{
    switch (role) {
    case AMCIK_ROLE_FINGERS:
        return 0.9;
    case AMCIK_ROLE_TOES:
        return 0.8;
    case AMCIK_ROLE_WRIST:
    case AMCIK_ROLE_HAND:
        return 0.7;
    case AMCIK_ROLE_NECK:
    case AMCIK_ROLE_HEAD:
        return 0.6;
    case AMCIK_ROLE_CLAVICLE:
    case AMCIK_ROLE_SPINE:
    case AMCIK_ROLE_FOOT:
        return 0.3;
    default:
        return 0.0;
    }
}
