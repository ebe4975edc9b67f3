placeholder console.js
