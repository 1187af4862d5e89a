:- use_module(library(lists)).
b0(1).
b0(2).
b1(2,3).
b1(3,2).
0.4::b2; 0.6::b3.
c4(a,a) :- b3, b1(X1,2), findall(T2,b1(X1,T2),L3Y1), member(X4,L3), b3, \+ b3, (b1(X1,X4) ; b2).
c4(b,b) :- b3, \+ b0(1), between(1,3,X1), c4(a,b), \+ b0(X1).
d5(S2,S2) :- b2, c4(X1,X1), sum_list([1,3,1],S2).
0.4::d5(X5,S6) :- b2, findall(T1,b0(T1),L2), member(X3,L2), c4(b,X4), between(1,2,X5), sum_list([],S6).
d6(2,1) :- c4(X1,X2).
f7 :- c4(X1,X2), \+ c4(X1,X1), b1(X3,X4), not(b3).
0.8::f7 :- b0(X1), member(X2,[2]), (d5(2,X1) ; b3), b0(X3), between(0,3,X4), sum_list([2,1],S5), d5(3,X6).
f7 :- d5(X1,X1), \+ d6(X1,X1), length([0,3,2],N2), c4(X3,X3), b1(2,N2), between(0,3,X4).
evidence(b2, true).
evidence(\+b3).
query(f7).
query(c4(Q0,a)).
