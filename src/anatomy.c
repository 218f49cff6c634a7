/*
 * anatomy.c - body parts and sides from bone names (anatomy.h).
 *
 * A name is cut into words (separators, case changes, digit runs), the side
 * word and the decorations (namespace, Biped prefix, chain index, end
 * marker) are taken out, and the words left, joined in lower case, are
 * looked up in one table of part spellings.  The table is the whole of the
 * knowledge: a convention amcik does not know yet is one more row.  Every
 * skeleton-wide pass is linear in the bones (the parents-first order gives
 * depths), so a skeleton of 65,535 bones costs no more than a scan; only
 * the matching of two skeletons allocates (its parts and chains, a few
 * ints a bone).
 *
 * Matching two skeletons (amcik_anatomy_match) goes by chains: the bones
 * of one body part (spine and chest count as one, the torso, since
 * conventions cut it differently: CMU's thorax is Mixamo's Spine2) and
 * one side, along the path from the root, are laid against the other
 * skeleton's.  Of two chains the shorter one's bones land on the longer
 * one's evenly, its first on the first and its last on the last; a chain
 * of one takes the first, so the rest of the longer chain, unmatched,
 * moves with it as one piece.
 */
#include "amcik/anatomy.h"

#include <ctype.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#define WORDS_MAX 16

static const char *const part_names[AMCIK_PART_COUNT] = {
    "none", "pelvis", "hip", "thigh", "shin", "foot", "toes", "spine", "chest", "neck", "head",
    "clavicle", "upperarm", "forearm", "wrist", "hand", "fingers", "thumb",
};

/* Spellings of each part, the words of a name joined in lower case.  "hip"
 * alone is the pelvis on the centre line and the thigh on a side (LeftHip is
 * a joint-style name of the thigh); "shoulder" is the clavicle, as Mixamo
 * and HumanIK name it. */
static const struct {
    const char *key;
    amcik_part part;
} spellings[] = {
    {"hips", AMCIK_PART_PELVIS},        {"pelvis", AMCIK_PART_PELVIS},
    {"root", AMCIK_PART_PELVIS},        {"hipjoint", AMCIK_PART_HIP},
    {"femur", AMCIK_PART_THIGH},        {"upleg", AMCIK_PART_THIGH},
    {"thigh", AMCIK_PART_THIGH},        {"upperleg", AMCIK_PART_THIGH},
    {"tibia", AMCIK_PART_SHIN},         {"leg", AMCIK_PART_SHIN},
    {"shin", AMCIK_PART_SHIN},          {"calf", AMCIK_PART_SHIN},
    {"knee", AMCIK_PART_SHIN},          {"lowerleg", AMCIK_PART_SHIN},
    {"foot", AMCIK_PART_FOOT},          {"ankle", AMCIK_PART_FOOT},
    {"toes", AMCIK_PART_TOES},          {"toe", AMCIK_PART_TOES},
    {"toebase", AMCIK_PART_TOES},       {"ball", AMCIK_PART_TOES},
    {"lowerback", AMCIK_PART_SPINE},    {"upperback", AMCIK_PART_SPINE},
    {"back", AMCIK_PART_SPINE},         {"spine", AMCIK_PART_SPINE},
    {"abdomen", AMCIK_PART_SPINE},      {"torso", AMCIK_PART_SPINE},
    {"thorax", AMCIK_PART_CHEST},
    {"chest", AMCIK_PART_CHEST},        {"upperchest", AMCIK_PART_CHEST},
    {"lowerneck", AMCIK_PART_NECK},     {"upperneck", AMCIK_PART_NECK},
    {"neck", AMCIK_PART_NECK},          {"head", AMCIK_PART_HEAD},
    {"headtop", AMCIK_PART_HEAD},       {"clavicle", AMCIK_PART_CLAVICLE},
    {"collar", AMCIK_PART_CLAVICLE},    {"collarbone", AMCIK_PART_CLAVICLE},
    {"shoulder", AMCIK_PART_CLAVICLE},  {"humerus", AMCIK_PART_UPPERARM},
    {"arm", AMCIK_PART_UPPERARM},       {"upperarm", AMCIK_PART_UPPERARM},
    {"radius", AMCIK_PART_FOREARM},     {"forearm", AMCIK_PART_FOREARM},
    {"lowerarm", AMCIK_PART_FOREARM},   {"elbow", AMCIK_PART_FOREARM},
    {"wrist", AMCIK_PART_WRIST},        {"hand", AMCIK_PART_HAND},
    {"fingers", AMCIK_PART_FINGERS},    {"finger", AMCIK_PART_FINGERS},
    {"fingerbase", AMCIK_PART_FINGERS}, {"handindex", AMCIK_PART_FINGERS},
    {"handmiddle", AMCIK_PART_FINGERS}, {"handring", AMCIK_PART_FINGERS},
    {"handpinky", AMCIK_PART_FINGERS},  {"index", AMCIK_PART_FINGERS},
    {"middle", AMCIK_PART_FINGERS},     {"ring", AMCIK_PART_FINGERS},
    {"pinky", AMCIK_PART_FINGERS},      {"thumb", AMCIK_PART_THUMB},
    {"handthumb", AMCIK_PART_THUMB},
};

const char *amcik_part_name(amcik_part p)
{
    return p >= 0 && p < AMCIK_PART_COUNT ? part_names[p] : "none";
}

static const double part_stiffness[AMCIK_PART_COUNT] = {
    [AMCIK_PART_FINGERS] = 0.9, [AMCIK_PART_THUMB] = 0.9, [AMCIK_PART_TOES] = 0.8,
    [AMCIK_PART_WRIST] = 0.7,   [AMCIK_PART_HAND] = 0.7,  [AMCIK_PART_NECK] = 0.6,
    [AMCIK_PART_HEAD] = 0.6,    [AMCIK_PART_CLAVICLE] = 0.3, [AMCIK_PART_SPINE] = 0.3,
    [AMCIK_PART_CHEST] = 0.3,   [AMCIK_PART_FOOT] = 0.3,
};

double amcik_part_stiffness(amcik_part p)
{
    return p > 0 && p < AMCIK_PART_COUNT ? part_stiffness[p] : 0;
}

double amcik_anatomy_stiffness(const char *name)
{
    return amcik_part_stiffness(amcik_anatomy_classify(name).part);
}

static amcik_part lookup(const char *key)
{
    /* The first letters before the call: most spellings differ there. */
    for (size_t i = 0; i < sizeof spellings / sizeof spellings[0]; i++)
        if (spellings[i].key[0] == key[0] && strcmp(spellings[i].key, key) == 0)
            return spellings[i].part;
    return AMCIK_PART_NONE;
}

/* A word of a name: where it stands in the name, so the side word can be
 * swapped in place. */
typedef struct word {
    size_t off, len;
} word;

static int is_sep(int c)
{
    return c == '_' || c == ' ' || c == '.' || c == '-' || c == ':';
}

/* Cuts s into words: at separators, before an upper-case letter that
 * follows a lower-case one or that starts a capitalised word after capitals
 * (LThumb -> L Thumb), and around digit runs. */
static int split(const char *s, word *w)
{
    int n = 0;
    size_t i = 0, len = strlen(s);
    while (i < len && n < WORDS_MAX) {
        while (i < len && is_sep((unsigned char)s[i]))
            i++;
        if (i >= len)
            break;
        size_t j = i + 1;
        int digit = isdigit((unsigned char)s[i]) != 0;
        for (; j < len && !is_sep((unsigned char)s[j]); j++) {
            int c = (unsigned char)s[j], p = (unsigned char)s[j - 1];
            if ((isdigit(c) != 0) != digit)
                break;
            if (!digit && isupper(c) && islower(p))
                break;
            if (!digit && isupper(c) && isupper(p) && j + 1 < len && islower((unsigned char)s[j + 1]))
                break;
        }
        w[n].off = i;
        w[n].len = j - i;
        n++;
        i = j;
    }
    return n;
}

static int word_is(const char *s, word w, const char *lower)
{
    size_t n = strlen(lower);
    if (w.len != n)
        return 0;
    for (size_t k = 0; k < n; k++)
        if (tolower((unsigned char)s[w.off + k]) != lower[k])
            return 0;
    return 1;
}

/* What a name says, with the span of its side word (len 0 when none). */
typedef struct parsed {
    amcik_bone_part bp;
    size_t side_off, side_len;
} parsed;

/* The words from first to n (skipping dropped ones), joined in lower case. */
static void join(const char *s, const word *w, const unsigned char *drop, int first, int n,
                 char *key, size_t cap)
{
    size_t k = 0;
    for (int i = first; i < n; i++) {
        if (drop[i])
            continue;
        for (size_t c = 0; c < w[i].len && k + 1 < cap; c++)
            key[k++] = (char)tolower((unsigned char)s[w[i].off + c]);
    }
    key[k] = '\0';
}

static parsed parse(const char *name)
{
    parsed out = {{AMCIK_PART_NONE, AMCIK_SIDE_CENTER, 0}, 0, 0};
    const char *colon = strrchr(name, ':');
    const char *s = colon ? colon + 1 : name;
    size_t base = (size_t)(s - name);
    word w[WORDS_MAX];
    unsigned char drop[WORDS_MAX] = {0};
    int n = split(s, w), first = 0;
    if (n >= 2 && word_is(s, w[0], "bip") && isdigit((unsigned char)s[w[1].off]))
        first = 2;
    for (int i = first; i < n; i++) {
        if (isdigit((unsigned char)s[w[i].off])) {
            drop[i] = 1;
        } else if (word_is(s, w[i], "end") || word_is(s, w[i], "site")) {
            drop[i] = 1;
            out.bp.end = 1;
        } else if (out.bp.side == AMCIK_SIDE_CENTER &&
                   (word_is(s, w[i], "left") || word_is(s, w[i], "l"))) {
            out.bp.side = AMCIK_SIDE_LEFT;
        } else if (out.bp.side == AMCIK_SIDE_CENTER &&
                   (word_is(s, w[i], "right") || word_is(s, w[i], "r"))) {
            out.bp.side = AMCIK_SIDE_RIGHT;
        } else {
            continue;
        }
        if (!drop[i]) {
            drop[i] = 1;
            out.side_off = base + w[i].off;
            out.side_len = w[i].len;
        }
    }
    char key[64];
    join(s, w, drop, first, n, key, sizeof key);
    amcik_part p = lookup(key);
    /* A side glued in front of a known part: CMU's lfemur and rhipjoint (but
     * not lowerback), all-lower or all-upper leftfoot and RIGHTUPLEG. */
    static const struct {
        const char *prefix;
        amcik_side side;
    } glued[] = {{"left", AMCIK_SIDE_LEFT}, {"right", AMCIK_SIDE_RIGHT},
                 {"l", AMCIK_SIDE_LEFT},    {"r", AMCIK_SIDE_RIGHT}};
    for (size_t g = 0; p == AMCIK_PART_NONE && out.bp.side == AMCIK_SIDE_CENTER && first < n &&
                       !drop[first] && g < sizeof glued / sizeof glued[0]; g++) {
        size_t k = strlen(glued[g].prefix);
        if (w[first].len <= k || strncmp(key, glued[g].prefix, k) != 0 || !lookup(key + k))
            continue;
        p = lookup(key + k);
        out.bp.side = glued[g].side;
        out.side_off = base + w[first].off;
        out.side_len = k;
    }
    if (p == AMCIK_PART_PELVIS && out.bp.side != AMCIK_SIDE_CENTER)
        p = AMCIK_PART_THIGH;   /* LeftHip: the joint of the thigh */
    if (key[0] && strcmp(key, "hip") == 0)
        p = out.bp.side == AMCIK_SIDE_CENTER ? AMCIK_PART_PELVIS : AMCIK_PART_THIGH;
    out.bp.part = p;
    if (p == AMCIK_PART_NONE) {
        out.bp.side = AMCIK_SIDE_CENTER;
        out.side_len = 0;
    }
    return out;
}

amcik_bone_part amcik_anatomy_classify(const char *name)
{
    return parse(name).bp;
}

void amcik_anatomy_parts(const amcik_skeleton *sk, amcik_bone_part *parts)
{
    for (int b = 0; b < sk->n_bones; b++)
        parts[b] = amcik_anatomy_classify(sk->bones[b].name);
    if (sk->n_bones > 0) {
        parts[0].part = AMCIK_PART_PELVIS;
        parts[0].side = AMCIK_SIDE_CENTER;
    }
}

int amcik_anatomy_find(const amcik_skeleton *sk, const amcik_bone_part *parts, amcik_part p,
                       amcik_side s)
{
    /* Parents come first in topo, so the first match is nearest the root. */
    for (int i = 0; i < sk->n_bones; i++) {
        int b = sk->topo ? sk->topo[i] : i;
        if (parts[b].part == p && parts[b].side == s && !parts[b].end)
            return b;
    }
    return -1;
}

/* The name with its side word swapped, in the word's own case. */
static int swapped_name(const char *name, char *out, size_t cap)
{
    parsed ps = parse(name);
    if (ps.bp.side == AMCIK_SIDE_CENTER || ps.side_len == 0)
        return 0;
    const char *from = name + ps.side_off;
    const char *to;
    char buf[8];
    if (ps.side_len == 1) {
        int c = (unsigned char)from[0];
        int r = tolower(c) == 'l' ? 'r' : 'l';
        buf[0] = (char)(isupper(c) ? toupper(r) : r);
        buf[1] = '\0';
        to = buf;
    } else {
        int left = tolower((unsigned char)from[0]) == 'l';
        int upper_all = isupper((unsigned char)from[0]) && isupper((unsigned char)from[1]);
        int cap_first = isupper((unsigned char)from[0]) != 0;
        const char *side_word = left ? "right" : "left";
        size_t k = 0;
        for (; side_word[k] && k + 1 < sizeof buf; k++)
            buf[k] = (char)(upper_all || (k == 0 && cap_first) ? toupper(side_word[k]) : side_word[k]);
        buf[k] = '\0';
        to = buf;
    }
    int n = snprintf(out, cap, "%.*s%s%s", (int)ps.side_off, name, to, from + ps.side_len);
    return n > 0 && (size_t)n < cap;
}

int amcik_anatomy_counterpart(const amcik_skeleton *sk, const amcik_bone_part *parts, int b)
{
    if (parts[b].side == AMCIK_SIDE_CENTER)
        return b;
    char other[AMCIK_NAME_MAX];
    if (swapped_name(sk->bones[b].name, other, sizeof other)) {
        int c = amcik_skeleton_find_bone(sk, other);
        if (c >= 0 && c != b)
            return c;
    }
    return -1;
}

/* first[k][s - AMCIK_SIDE_LEFT]: the first bone nearest the root (topo
 * order) of part want[k] on side s, not an end marker and not the root;
 * -1 for none.  Each name is classified once. */
static void first_parts(const amcik_skeleton *sk, const amcik_part *want, int n_want,
                        int (*first)[2])
{
    for (int k = 0; k < n_want; k++)
        first[k][0] = first[k][1] = -1;
    for (int i = 0; i < sk->n_bones; i++) {
        int b = sk->topo ? sk->topo[i] : i;
        if (b == 0)
            continue;
        amcik_bone_part bp = amcik_anatomy_classify(sk->bones[b].name);
        if (bp.end || (bp.side != AMCIK_SIDE_LEFT && bp.side != AMCIK_SIDE_RIGHT))
            continue;
        for (int k = 0; k < n_want; k++)
            if (bp.part == want[k] && first[k][bp.side - AMCIK_SIDE_LEFT] < 0)
                first[k][bp.side - AMCIK_SIDE_LEFT] = b;
    }
}

int amcik_anatomy_feet(const amcik_skeleton *sk, int *feet, int max)
{
    static const amcik_part want[2] = {AMCIK_PART_TOES, AMCIK_PART_FOOT};
    int first[2][2], n = 0;
    first_parts(sk, want, 2, first);
    for (int k = 0; k < 2 && n == 0; k++)
        for (int s = 0; s < 2 && n < max; s++)
            if (first[k][s] >= 0)
                feet[n++] = first[k][s];
    return n;
}

int amcik_anatomy_follow(const amcik_skeleton *sk, int *bones, int max)
{
    static const amcik_part want[2] = {AMCIK_PART_FOOT, AMCIK_PART_HAND};
    int first[2][2], n = 0;
    first_parts(sk, want, 2, first);
    for (int k = 0; k < 2; k++)
        for (int s = 0; s < 2 && n < max; s++)
            if (first[k][s] >= 0)
                bones[n++] = first[k][s];
    return n;
}

/* The chain groups: parts that are matched as one chain.  The torso is the
 * spine and the chest together (where one convention's chest is another's
 * last spine bone); every other part is its own group. */
static int group_of(amcik_part p)
{
    return p == AMCIK_PART_CHEST ? AMCIK_PART_SPINE : (int)p;
}

/* The bones of group g on side s that are still free (free_[b]), as the
 * chain a path from the root meets them: in parents-first order, a bone
 * joining when the nearest ancestor of the group is the chain's last bone,
 * so a branching group (fingers) gives its first branch.  near is scratch
 * (n_bones ints).  Returns the chain's length. */
static int chain_of(const amcik_skeleton *sk, const amcik_bone_part *parts,
                    const unsigned char *free_, int g, amcik_side s, int *near, int *chain)
{
    int n = 0;
    for (int i = 0; i < sk->n_bones; i++) {
        int b = sk->topo[i], p = sk->bones[b].parent;
        int in = b != 0 && free_[b] && !parts[b].end && parts[b].part != AMCIK_PART_NONE &&
                 group_of(parts[b].part) == g && parts[b].side == s;
        /* near[b]: the nearest strict ancestor of the group, -1 if none. */
        int up = p < 0 ? -1 : (p != 0 && free_[p] && !parts[p].end && parts[p].part != AMCIK_PART_NONE &&
                               group_of(parts[p].part) == g && parts[p].side == s) ? p : near[p];
        near[b] = up;
        if (in && (n == 0 || up == chain[n - 1]))
            chain[n++] = b;
    }
    return n;
}

int amcik_anatomy_match(const amcik_skeleton *src, const amcik_skeleton *dst, int *map,
                        amcik_error *err)
{
    int ns = src->n_bones, nd = dst->n_bones;
    amcik_bone_part *ps = malloc((size_t)ns * sizeof *ps), *pd = malloc((size_t)nd * sizeof *pd);
    unsigned char *fs = malloc((size_t)ns), *fd = malloc((size_t)nd);
    int *near = malloc((size_t)(ns > nd ? ns : nd) * sizeof *near);
    int *cs = malloc((size_t)ns * sizeof *cs), *cd = malloc((size_t)nd * sizeof *cd);
    if (!ps || !pd || !fs || !fd || !near || !cs || !cd) {
        free(ps), free(pd), free(fs), free(fd), free(near), free(cs), free(cd);
        return amcik_fail(err, AMCIK_E_NOMEM, NULL, 0, 0, "out of memory");
    }
    amcik_anatomy_parts(src, ps);
    amcik_anatomy_parts(dst, pd);
    memset(fd, 1, (size_t)nd);
    for (int b = 0; b < ns; b++)
        if (map[b] >= 0 && map[b] < nd)
            fd[map[b]] = 0;
    if (map[0] < 0 && fd[0]) {
        map[0] = 0;
        fd[0] = 0;
    }
    for (int b = 0; b < ns; b++)
        fs[b] = map[b] < 0;
    for (int g = AMCIK_PART_PELVIS; g < AMCIK_PART_COUNT; g++) {
        if (group_of((amcik_part)g) != g)
            continue;
        for (int s = AMCIK_SIDE_CENTER; s <= AMCIK_SIDE_RIGHT; s++) {
            int n = chain_of(src, ps, fs, g, (amcik_side)s, near, cs);
            int m = chain_of(dst, pd, fd, g, (amcik_side)s, near, cd);
            int k = n < m ? n : m, l = n < m ? m : n;
            for (int i = 0; i < k; i++) {
                int j = k == 1 ? 0 : (2 * i * (l - 1) + (k - 1)) / (2 * (k - 1));
                int a = n <= m ? cs[i] : cs[j], d = n <= m ? cd[j] : cd[i];
                map[a] = d;
                fs[a] = 0;
                fd[d] = 0;
            }
        }
    }
    /* Bones of no known part: the target bone of the same name, if free. */
    for (int b = 1; b < ns; b++) {
        if (map[b] >= 0 || ps[b].part != AMCIK_PART_NONE)
            continue;
        int d = amcik_skeleton_find_bone(dst, src->bones[b].name);
        if (d > 0 && fd[d]) {
            map[b] = d;
            fd[d] = 0;
        }
    }
    free(ps), free(pd), free(fs), free(fd), free(near), free(cs), free(cd);
    return AMCIK_OK;
}
