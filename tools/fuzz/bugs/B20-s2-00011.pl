:- use_module(library(lists)).
b0(1).
b0(2).
b0(3).
b1(1,2).
b1(1,3).
b1(2,2).
b1(3,2).
b1(3,3).
0.4::b2(X0,X1) :- b1(X0,X1).
1/3::b3(X0) :- b0(X0).
0.1::b4; 0.2::b5.
0.3::c6(X1,b) :- b0(X1), findall(T2,b2(T2,X1),L3), L3 = [], b2(X1,X1).
c6(X2,a) :- b1(X1,X1), between(0,2,X2).
0.6::c7(b,1) :- b5, findall(T1,b3(T1),L2), L2 \= [], b5, not(b0(2)), between(0,1,X3), findall(T4,b3(T4),L5), sum_list(L5,S6), b4, Z7 = X3, findall(T8,b2(T8,2),L9), length(L9,N10).
0.5::d8(X1,a); 0.5::d8(3,a) :- b3(X1), b2(X2,X3), Y4 is min(X3,2), between(-1,4,Y4), length([3],N5), b1(X3,X2), \+ c6(X2,b).
0.15::d8(X3,a); 0.15::d8(3,a) :- b5, d9, findall(T1,b3(T1),L2), L2 \= [], d9, between(1,2,X3).
1/3::d9 :- b0(X1), \+ c6(2,a).
d9 :- c7(X1,X2), not(b5).
0.9::d9 :- b1(2,X1), Y2 is min(X1,0), between(-1,4,Y2), b5, between(1,1,X3), member(X4,[3,3,0]).
f10(a) :- b3(X1), \+ b2(X1,X1), Y2 is(X1,X1), Y2 is max(X1,0), between(-1,4,Y2), b3(X3), \+ d8(X3,b), findall(T4,b0(T4),L5), length(L5,N6), (d9 ; \+ c7(a,3)).
f11(X1) :- b3(X1), member(X2,[0,1]), b0(X3), \+ b3(X3), Y4 is (X1 + 0), between(-1,4,Y4).
f11(S2) :- d9, between(1,3,X1), b0(X1), \+ d8(X1,a), sum_list([2,1,1],S2).
f11(X1) :- b0(X1), \+ b4.
evidence(d8(2,a), false).
evidence(b5, false).
query(d8(Q0,Q1)).
query(b0(Q0)).
