/*
 * csv.h — one text cell of a CSV file: the one rule every CSV writer of
 * openofm follows (the cycle tables, `ofm c3d export`, the model outputs).
 *
 * Owns nothing.
 *
 * Quoting (RFC 4180): a cell holding a comma, a double quote, CR or LF is
 * written in double quotes, a double quote doubled.
 *
 * Formulas (OWASP, "CSV Injection"): a spreadsheet (Excel, LibreOffice,
 * Google Sheets) runs a cell that begins with =, +, -, @, tab or CR as a
 * formula; a trial named "=HYPERLINK(...).c3d" or a C3D label "@SUM(..)"
 * would. Such a text is written with a single quote before it, and the cell
 * quoted: "'=HYPERLINK(...).c3d". A cell that is a decimal number
 * ("-12.5", "+3", "1e-3": sign, digits, point, exponent) is a number, not
 * a formula, and is left as it is. Python's csv module, pandas and R read
 * the neutralised cell back as the text with the quote.
 */
#ifndef OFM_UTIL_CSV_H
#define OFM_UTIL_CSV_H

#include <stdio.h>

/* 1 when the text s is neutralised: it begins with = + - @ tab or CR and
 * is not a decimal number. */
int ofm_csv_is_formula(const char *s);

/* Write s as one CSV cell (no separator): neutralised and quoted as above.
 * Returns 0, or EOF on a write error. */
int ofm_csv_cell(FILE *f, const char *s);

#endif
