/*
 * test_report.c - the pieces of the report below the pictures: the
 * position coding (round trip, the bytes of known values), the strict
 * statistics CSV and JSON readers (values, quoting, exact errors), the
 * chart's ticks, Douglas-Peucker bound and axis mapping, SVG escaping, and
 * a whole report whose names try to end its <script> element.
 */
#include "helpers.h"
#include "amcik/amc.h"
#include "amcik/asf.h"
#include "amcik/chart.h"
#include "amcik/json.h"
#include "amcik/report.h"
#include "amcik/stats_csv.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static void test_coding(void **state)
{
    (void)state;
    /* 5, 7, 9, 9: raw 5, first difference 2, then second differences 0, -2. */
    long long v[4] = {5, 7, 9, 9}, back[4];
    unsigned char buf[64];
    size_t n = amcik_report_encode(v, 4, buf);
    unsigned char want[4] = {10, 4, 0, 3};
    assert_int_equal(n, 4);
    assert_memory_equal(buf, want, 4);
    assert_int_equal(amcik_report_decode(buf, n, back, 4), 4);
    assert_memory_equal(back, v, sizeof v);
    /* Large and negative values, random walks: exact round trips. */
    uint64_t seed = 12345;
    long long w[500], w2[500];
    unsigned char big[5000];
    for (int i = 0; i < 500; i++)
        w[i] = i == 0 ? -4503599627370496LL : (long long)amcik_test_uniform(&seed, -70000, 70000);
    n = amcik_report_encode(w, 500, big);
    assert_true(n <= sizeof big);
    assert_int_equal(amcik_report_decode(big, n, w2, 500), (long)n);
    assert_memory_equal(w, w2, sizeof w);
    /* Truncated input is refused. */
    assert_int_equal(amcik_report_decode(big, n - 1, w2, 500), -1);
}

static const char *H = "frame,constraint,target_x,target_y,target_z,achieved_x,achieved_y,achieved_z,"
                       "error_before,error_after,iterations,status,at_limits,max_delta_deg";

static int parse(amcik_stats_table *t, const char *body, amcik_error *err)
{
    static char buf[4096];
    snprintf(buf, sizeof buf, "%s\n%s", H, body);
    return amcik_stats_csv_parse(t, buf, strlen(buf), "s.csv", err);
}

static void test_stats_csv(void **state)
{
    (void)state;
    amcik_stats_table t;
    amcik_error err;
    assert_int_equal(parse(&t, "4,a,1,2,3,4,5,6,7,8,9,singular,10,11.5\n"
                               "4,\"b \"\"x\"\"\",-1e2,0,0,0,0,0,0,0,0,max_iterations,0,0\r\n"
                               "6,a,0,0,0,0,0,0,0,0,0,converged,0,0", &err), AMCIK_OK);
    assert_int_equal(t.n_rows, 3);
    assert_int_equal(t.n_names, 2);
    assert_string_equal(t.names[0], "a");
    assert_string_equal(t.names[1], "b \"x\"");
    const amcik_solve_row *r = &t.rows[0];
    assert_int_equal(r->frame, 4);
    assert_int_equal(r->eff, 0);
    assert_true(r->target[0] == 1 && r->target[2] == 3 && r->achieved[1] == 5);
    assert_true(r->error_before == 7 && r->error_after == 8 && r->max_delta_deg == 11.5);
    assert_int_equal(r->iterations, 9);
    assert_int_equal(r->status, AMCIK_IK_SINGULAR);
    assert_int_equal(r->at_limits, 10);
    assert_int_equal(t.rows[1].eff, 1);
    assert_true(t.rows[1].target[0] == -100);
    assert_int_equal(t.rows[1].status, AMCIK_IK_MAX_ITERATIONS);
    assert_int_equal(t.line[2], 4);
    assert_int_equal(amcik_stats_table_find(&t, "b \"x\""), 1);
    amcik_stats_table_release(&t);

    /* Plan order from the frames: b alone on frame 1, then a before b. */
    assert_int_equal(parse(&t, "1,b,0,0,0,0,0,0,0,0,0,converged,0,0\n"
                               "2,a,0,0,0,0,0,0,0,0,0,converged,0,0\n"
                               "2,b,0,0,0,0,0,0,0,0,0,converged,0,0\n", &err), AMCIK_OK);
    assert_string_equal(t.names[0], "a");
    assert_string_equal(t.names[1], "b");
    assert_int_equal(t.rows[0].eff, 1);
    assert_int_equal(t.rows[1].eff, 0);
    amcik_stats_table_release(&t);

    static const struct { const char *body; long line, col; const char *msg; } bad[] = {
        {"1,a,1,2,3,4,5,6,7,8,9,converged,0,1,2\n", 2, 37, "row has more than 14 fields"},
        {"1,,1,2,3,4,5,6,7,8,9,converged,0,1\n", 2, 3, "empty constraint name"},
        {"-1,a,1,2,3,4,5,6,7,8,9,converged,0,1\n", 2, 1, "frame '-1' is not a whole number >= 0"},
        {"1,a,1,2,3,4,5,6,7,8,9,converged,0,nan\n", 2, 35, "max_delta_deg 'nan' is not a number"},
        {"1,a,1,2,3,4,5,6,7,8,9,converged,0,1e999\n", 2, 35, "max_delta_deg '1e999' is not a number"},
        {"1,a,\"1\"x,2,3,4,5,6,7,8,9,converged,0,1\n", 2, 8, "expected ',' or the end of the line after a quoted field"},
        {"1,a,1,2,3,4,5,6,7,8,9,converged,0,1\r", 2, 36, "carriage return not followed by a line feed"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_int_equal(parse(&t, bad[i].body, &err), AMCIK_E_DATA);
        assert_string_equal(err.msg, bad[i].msg);
        assert_int_equal(err.line, bad[i].line);
        assert_int_equal(err.column, bad[i].col);
        assert_int_equal(t.n_rows, 0);
    }
    assert_int_equal(amcik_stats_csv_parse(&t, "", 0, "e.csv", &err), AMCIK_E_DATA);
    assert_string_equal(err.msg, "empty file: expected the header 'frame,constraint,...'");
}

static void test_json(void **state)
{
    (void)state;
    static const char doc[] = "{\n  \"frames\": 360, \"x\": -1.50e+1, \"ok\": true, \"no\": null,\n"
                              "  \"name\": \"caf\\u00e9 \\ud83d\\ude00 \\\"q\\\"\",\n"
                              "  \"list\": [{\"a\": 1}, {\"b\": [false]}], \"empty\": {}\n}\n";
    amcik_json j;
    amcik_error err;
    assert_int_equal(amcik_json_parse(&j, doc, sizeof doc - 1, "d.json", &err), AMCIK_OK);
    assert_int_equal(j.type, AMCIK_JSON_OBJECT);
    assert_int_equal(j.n, 7);
    const amcik_json *x = amcik_json_get(&j, "x");
    assert_int_equal(x->type, AMCIK_JSON_NUMBER);
    assert_string_equal(x->text, "-1.50e+1");
    assert_true(x->number == -15);
    assert_string_equal(amcik_json_get(&j, "name")->text, "caf\xc3\xa9 \xf0\x9f\x98\x80 \"q\"");
    assert_int_equal(amcik_json_get(&j, "ok")->type, AMCIK_JSON_TRUE);
    assert_int_equal(amcik_json_get(&j, "no")->type, AMCIK_JSON_NULL);
    const amcik_json *l = amcik_json_get(&j, "list");
    assert_int_equal(l->n, 2);
    assert_int_equal(amcik_json_get(&l->items[1], "b")->items[0].type, AMCIK_JSON_FALSE);
    assert_null(amcik_json_get(&j, "missing"));
    amcik_json_release(&j);

    static const struct { const char *text; long line, col; const char *msg; } bad[] = {
        {"[1, 2,]", 1, 7, "trailing comma, found ']'"},
        {"{\"a\": 1 \"b\": 2}", 1, 9, "expected ',' or '}', found '\"'"},
        {"01", 1, 2, "expected the end of the document, found '1'"},
        {"1.", 1, 3, "malformed number, found the end of the file"},
        {"\"\\ud800\"", 1, 2, "high surrogate \\ud800 without its low half"},
        {"\"a\nb\"", 1, 3, "control character in a string (write it as \\uXXXX), found byte 0x0a"},
        {"[1]\n x", 2, 2, "expected the end of the document, found 'x'"},
        {"NaN", 1, 1, "expected a value, found 'N'"},
        {"", 1, 1, "expected a value, found the end of the file"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_int_equal(amcik_json_parse(&j, bad[i].text, strlen(bad[i].text), "b.json", &err), AMCIK_E_DATA);
        assert_string_equal(err.msg, bad[i].msg);
        assert_int_equal(err.line, bad[i].line);
        assert_int_equal(err.column, bad[i].col);
    }
    char deep[200];
    memset(deep, '[', 70);
    memset(deep + 70, ']', 70);
    assert_int_equal(amcik_json_parse(&j, deep, 140, "d.json", &err), AMCIK_E_DATA);
    assert_string_equal(err.msg, "nested more than 64 deep");
}

static void test_chart_pieces(void **state)
{
    (void)state;
    double first, step;
    assert_int_equal(amcik_ticks(0, 10, 4, &first, &step), 6);
    assert_true(first == 0 && step == 2);
    assert_int_equal(amcik_ticks(-0.03, 0.9, 4, &first, &step), 5);
    assert_true(step == 0.2);
    assert_near(first, 0, 1e-15);
    /* Douglas-Peucker: every dropped point within the tolerance of the
     * kept polyline; a straight line keeps its two ends. */
    enum { N = 400 };
    double xy[2 * N];
    unsigned char keep[N];
    long stack[2 * N];
    for (int i = 0; i < N; i++) {
        xy[2 * i] = i * 0.5;
        xy[2 * i + 1] = 40 * sin(i * 0.05) + (i == 200 ? 30 : 0);
    }
    long kept = amcik_simplify(xy, N, 0.25, keep, stack);
    assert_true(kept < N / 2);
    assert_true(keep[0] && keep[N - 1] && keep[200]);
    int a = 0;
    for (int i = 1; i < N; i++) {
        if (!keep[i])
            continue;
        for (int k = a + 1; k < i; k++) {
            double dx = xy[2 * i] - xy[2 * a], dy = xy[2 * i + 1] - xy[2 * a + 1];
            double t = ((xy[2 * k] - xy[2 * a]) * dx + (xy[2 * k + 1] - xy[2 * a + 1]) * dy) / (dx * dx + dy * dy);
            t = t < 0 ? 0 : t > 1 ? 1 : t;
            double ex = xy[2 * a] + t * dx - xy[2 * k], ey = xy[2 * a + 1] + t * dy - xy[2 * k + 1];
            assert_true(sqrt(ex * ex + ey * ey) <= 0.25);
        }
        a = i;
    }
    for (int i = 0; i < N; i++)
        xy[2 * i + 1] = 3;
    assert_int_equal(amcik_simplify(xy, N, 0.25, keep, stack), 2);
    /* The mapping: frames 1..101 across the plot area, values rounded out
     * to ticks. */
    double fx[3] = {1, 51, 101}, fy[3] = {0.1, 0.5, 0.9};
    amcik_series s = {fx, fy, 3, 0, 1, 0, NULL};
    amcik_panel p = {"p", 1, &s, 0, NULL, 0, NULL, 0, NULL, 0, 0, 0};
    amcik_chart ch = {"t", "frame", 500, 100, 1, 101, 1, &p, 0, NULL};
    amcik_panel_map m;
    amcik_chart_map(&ch, 0, &m);
    assert_true(m.f0 == 1 && m.f1 == 101);
    assert_true(m.x0 < m.x1 && m.y0 > m.y1);
    assert_near(m.v0, 0, 1e-12);
    assert_near(m.v1, 1, 1e-12);
    char *text = NULL;
    size_t len = 0;
    FILE *fp = open_memstream(&text, &len);
    amcik_canvas c;
    amcik_error err;
    assert_int_equal(amcik_canvas_begin(&c, AMCIK_CANVAS_SVG, fp, 500, amcik_chart_height(&ch), 0xffffff,
                                        1, 1, NULL, &err), AMCIK_OK);
    assert_int_equal(amcik_chart_draw(&c, &ch, &err), AMCIK_OK);
    amcik_canvas_text(&c, 0, 0, 10, 0, AMCIK_ANCHOR_START, "a<b & \"c\"");
    assert_int_equal(amcik_canvas_end(&c, &err), AMCIK_OK);
    fclose(fp);
    assert_non_null(strstr(text, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns="));
    assert_non_null(strstr(text, ">a&lt;b &amp; &quot;c&quot;</text>"));
    char attrs[256];
    snprintf(attrs, sizeof attrs, "class=\"panel\" data-f0=\"1\" data-f1=\"101\" data-x0=\"%.10g\"", m.x0);
    assert_non_null(strstr(text, attrs));
    free(text);
}

static void test_report_script_safe(void **state)
{
    (void)state;
    amcik_skeleton sk;
    amcik_motion m;
    amcik_error err;
    assert_int_equal(amcik_asf_load(&sk, amcik_test_data("tiny.asf"), NULL, NULL, &err), AMCIK_OK);
    amcik_motion_init(&m);
    assert_int_equal(amcik_amc_load(&m, &sk, amcik_test_data("tiny.amc"), &err), AMCIK_OK);
    amcik_stats_table t;
    assert_int_equal(parse(&t, "2,</script><b>,1,2,3,1,2,3,0,0,1,converged,0,0\n", &err), AMCIK_OK);
    int foot = amcik_skeleton_find_bone(&sk, "foot");
    amcik_report_input in;
    memset(&in, 0, sizeof in);
    in.sk = in.res_sk = &sk;
    in.m = in.res = &m;
    in.motion_path = "</script>.amc";
    in.stats = &t;
    in.n_feet = 1;
    in.feet = &foot;
    amcik_contact_params_default(&in.contacts);
    amcik_report r;
    assert_int_equal(amcik_report_prepare(&r, &in, &err), AMCIK_OK);
    assert_true(amcik_report_has(&r, AMCIK_PIC_ERRORS));
    assert_false(amcik_report_has(&r, AMCIK_PIC_CHANNELS));   /* the result is the source */
    char *text = NULL;
    size_t len = 0;
    FILE *fp = open_memstream(&text, &len);
    assert_int_equal(amcik_report_write_html(fp, &r, &err), AMCIK_OK);
    fclose(fp);
    /* Exactly the two script elements close; the names are escaped. */
    int closes = 0;
    for (const char *p = text; (p = strstr(p, "</script")); p++)
        closes++;
    assert_int_equal(closes, 2);
    assert_non_null(strstr(text, "\"name\":\"\\u003c/script\\u003e\\u003cb\\u003e\""));
    assert_non_null(strstr(text, "<title>amcik report: &lt;/script&gt;.amc</title>"));
    free(text);
    amcik_report_release(&r);
    amcik_stats_table_release(&t);
    amcik_motion_release(&m);
    amcik_skeleton_release(&sk);
    assert_string_equal(amcik_picture_name(AMCIK_PIC_SHEET), "sheet");
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_coding),       cmocka_unit_test(test_stats_csv),
        cmocka_unit_test(test_json),         cmocka_unit_test(test_chart_pieces),
        cmocka_unit_test(test_report_script_safe),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
