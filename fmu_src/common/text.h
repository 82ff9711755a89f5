/* Numbers in messages: the shortest text that reads back, and bounds to six
 * digits.  Shared by the model's and the instance's messages. */
#ifndef TEXT_H
#define TEXT_H

/* Shortest decimal text that reads back as exactly v ("0.005", not
 * "0.0050000000000000001"), in buf of at least 32 chars; returns buf. */
const char *text_num(char *buf, double v);
/* A bound derived from other values (a linkage's reach), to six digits:
 * 0.0111, not 0.011099999999999999. */
const char *text_bound(char *buf, double v);

/* The same in a temporary buffer that lives until the end of the enclosing
 * block: for message arguments. */
#define TXT_NUM(v) text_num((char[32]){0}, (v))
#define TXT_BOUND(v) text_bound((char[32]){0}, (v))

#endif
