"""Small field files shared by the loader and command-line tests."""

from __future__ import annotations

GOOD = "id,x,y,z,kind,unreliable\n0,0,0,0,A,0\n1,10,0,0,V,1\n2,20,0,0,H,0\n3,30,0,0,B,0\n"

# (file text, the part of the message that must appear)
BAD_CSV = {
    "missing A": ("id,x,y,z,kind\n1,10,0,0,V\n3,30,0,0,B\n", "missing A point"),
    "missing B": ("id,x,y,z,kind\n0,0,0,0,A\n1,10,0,0,V\n", "missing B point"),
    "duplicate A": ("id,x,y,z,kind\n0,0,0,0,A\n1,1,0,0,A\n3,30,0,0,B\n", "row 3: duplicate A point"),
    "duplicate B": ("id,x,y,z,kind\n0,0,0,0,A\n1,1,0,0,B\n3,30,0,0,B\n", "row 4: duplicate B point"),
    "unknown kind": ("id,x,y,z,kind\n0,0,0,0,A\n1,1,0,0,Q\n3,30,0,0,B\n", "row 3: unknown kind 'Q'"),
    "non-numeric coordinate": ("id,x,y,z,kind\n0,0,0,0,A\n1,1,abc,0,V\n3,30,0,0,B\n", "row 3: y is not a number"),
    "NaN coordinate": ("id,x,y,z,kind\n0,0,0,0,A\n1,1,0,nan,V\n3,30,0,0,B\n", "row 3: z is not a finite number"),
    "missing coordinate": ("id,x,y,z,kind\n0,0,0,0,A\n1,1,,0,V\n3,30,0,0,B\n", "row 3: y is missing"),
    "duplicate id": ("id,x,y,z,kind\n0,0,0,0,A\n1,1,0,0,V\n1,2,0,0,H\n3,30,0,0,B\n", "row 4: duplicate id 1"),
    "empty file": ("", "empty file"),
    "header only": ("id,x,y,z,kind,unreliable\n", "no data rows"),
    "bad header": ("a,b,c\n1,2,3\n", "row 1: header must be id,x,y,z,kind"),
    "short row": ("id,x,y,z,kind\n0,0,0,0,A\n1,1,0\n3,30,0,0,B\n", "row 3: expected at least 5 columns"),
    "bad flag": ("id,x,y,z,kind,unreliable\n0,0,0,0,A,0\n1,1,0,0,V,maybe\n3,30,0,0,B,0\n", "row 3: unreliable flag"),
    "negative id": ("id,x,y,z,kind\n-1,0,0,0,A\n3,30,0,0,B\n", "row 2: id must be a non-negative integer"),
}
